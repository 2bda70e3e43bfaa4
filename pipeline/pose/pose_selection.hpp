#pragma once

// Automatic pose selection (thesis §4.2.1-4.2.3), from depth only: per frame, Otsu removes the
// background and k-means quantises the foreground depth into classes; the area of the closest
// class is large when the flat chest and abdomen face the camera and small when an arm is the
// nearest part. Along the sequence that area is smoothed (Gaussian, sigma 10 frames); the two
// frames where the smoothed curve crosses its mean are the lateral poses, the frontal pose is
// midway between them, and the silhouette centroids tell left from right.

#include <array>
#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipeline/pose/foreground.hpp"

namespace tb::pose {

// Which lateral view is Left: thesis §4.2.3 takes the view whose silhouette centroid is nearer
// the right border of the image.
enum class LeftViewSide { Right, Left };

struct PoseParams {
  ForegroundParams foreground = [] {
    ForegroundParams f;
    f.largest_component = false;  // speed: the closest class is measured on the whole foreground
    return f;
  }();
  // Number of k-means depth classes of the foreground. The thesis tuned it "experimentally", so
  // that the major body parts stay separate (its figure 4.6). Measured on the thesis7 set (seed
  // 1; success frontal / right / left, `torsobench poses --kmeans-classes K`): 3 classes
  // 100 / 28.6 / 42.9 %, 4: 85.7 / 28.6 / 42.9, 5: 71.4 / 28.6 / 14.3. With more classes the
  // torso front itself is split (the breasts become a class of their own) and the frontal
  // plateau of the curve gets a dip; 3 keeps chest, breasts and abdomen together.
  int kmeans_classes = 3;
  double smoothing_sigma_frames = 10.0;  // thesis §4.2.2
  LeftViewSide left_view_side = LeftViewSide::Right;
  // The out-of-frame check: foreground on the left or right image border counts as the patient
  // only within this depth behind the foreground's median depth. A person, elbows out, spans
  // well under it; the floor the Otsu split keeps in a bottom corner (seen at 2 m behind a
  // patient at 1 m with a low camera) lies beyond it.
  double person_depth_span_mm = 600.0;

  void validate() const;  // throws std::invalid_argument naming the parameter
  // Frames the smoothing needs (a full kernel of +-3 sigma).
  std::size_t min_frames() const;
};

struct FrameMeasure {
  bool has_depth = false;  // any valid pixel
  bool person = false;     // a foreground was found (ForegroundParams checks)
  int foreground_px = 0;
  int closest_area_px = 0;    // pixels of the closest k-means class
  double centroid_x = 0.0;    // silhouette centroid column
  bool touches_side = false;  // the patient reaches the left or right image border (see
                              // PoseParams::person_depth_span_mm)
};

FrameMeasure measure_frame(const cv::Mat& depth_mm, const PoseParams& params);

// Gaussian smoothing of a sequence; the ends are padded by replicating the end values.
std::vector<double> gaussian_smooth(const std::vector<double>& values, double sigma);

enum class PoseStatus { Ok, AllInvalid, NoPerson, TooFewFrames, NoCrossing, OutOfFrame };
const char* to_string(PoseStatus status);

struct PoseSelection {
  PoseStatus status = PoseStatus::Ok;
  std::string message;                     // why, when status != Ok
  std::array<std::size_t, 3> index{};      // sequence positions, in io::kViews order (L, F, R)
  std::array<std::size_t, 2> crossings{};  // the two mean crossings, in sequence order
  std::vector<double> area;                // raw closest-region area per frame (px)
  std::vector<double> smoothed;            // after the Gaussian
  double mean = 0.0;                       // mean of the smoothed curve

  bool ok() const { return status == PoseStatus::Ok; }
};

// Selects the poses from the per-frame measures of a sequence (in time order).
PoseSelection select_poses(const std::vector<FrameMeasure>& measures, const PoseParams& params);

}  // namespace tb::pose
