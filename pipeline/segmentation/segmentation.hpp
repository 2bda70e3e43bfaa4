#pragma once

// Rigid body-part segmentation on depth maps (thesis §4.3): rPC_F, wPC_F on the frontal view,
// rPC_L / rPC_R on the lateral views with the frontal torso limits. The vertical cut of wPC_L /
// wPC_R, the one 3D step, is in vertical_cut.hpp.

#include <opencv2/core.hpp>
#include <string>

#include "pipeline/io/enum_names.hpp"
#include "pipeline/pose/foreground.hpp"
#include "pipeline/segmentation/arms.hpp"
#include "pipeline/segmentation/torso_limits.hpp"

namespace tb::seg {

struct SegmentationParams {
  pose::ForegroundParams foreground;  // Otsu, largest region kept
  BottomLimitParams bottom;
  EdgeParams edge;
  bool oblique_cut = true;          // the 45° shoulder cut (rPC_F, wPC_F)
  bool lateral_oblique_cut = true;  // the same cut on the near arm's side of rPC_L / rPC_R
  // Which image side of a lateral view the near arm covers. View: the torso's back edge, the
  // image's left in the right view and its right in the left view (a body whose right side faces
  // the camera faces the image's right). Nearer: the side whose band pixels are nearer on
  // average (an elbow pointing back is farther than the front of the torso, and fools it).
  enum class ArmSide { View, Nearer };
  ArmSide lateral_arm_side = ArmSide::View;

  void validate() const;
};

enum class SegStatus { Ok, NoPerson, NoTopLimit, NoBottomLimit, NoTorsoEdge };
const char* to_string(SegStatus s);

struct FrontalSegmentation {
  SegStatus status = SegStatus::Ok;
  std::string message;           // why it failed, or a note (BL estimated) when ok
  int top = -1, bottom = -1;     // TL and BL rows
  cv::Point centroid{-1, -1};    // of the torso between TL and BL
  cv::Mat foreground, rpc, wpc;  // CV_8UC1 0/255
  TorsoEdge left_edge, right_edge;
  bool ok() const { return status == SegStatus::Ok; }
};

// `focal_px`: the depth camera's vertical focal length (scales BL's search window).
FrontalSegmentation segment_frontal(const cv::Mat& depth_mm, double focal_px,
                                    const SegmentationParams& params);

struct LateralSegmentation {
  SegStatus status = SegStatus::Ok;
  std::string message;
  Side arm_side = Side::Left;  // image side of the arm nearest the camera
  cv::Mat foreground, rpc;
  TorsoEdge edge;
  bool ok() const { return status == SegStatus::Ok; }
};

enum class LateralView { Left, Right };  // the patient's left / right side towards the camera
inline constexpr io::EnumName<SegmentationParams::ArmSide> kArmSideNames[] = {
    {SegmentationParams::ArmSide::View, "view"}, {SegmentationParams::ArmSide::Nearer, "nearer"}};
const char* to_string(SegmentationParams::ArmSide s);

// `top` / `bottom`: the frontal view's TL and BL.
LateralSegmentation segment_lateral(const cv::Mat& depth_mm, LateralView view, int top, int bottom,
                                    const SegmentationParams& params);

}  // namespace tb::seg
