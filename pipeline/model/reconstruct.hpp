#pragma once

// One patient's reconstruction under one scenario and one fine-registration method: poses,
// segmentation, the clouds of each view, the registration of both lateral views to the frontal
// one, and the merged model (thesis §4.2-4.5). Reads like the pipeline; the stages are calls.

#include <array>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "pipeline/cloud/color_depth.hpp"
#include "pipeline/cloud/depth_filters.hpp"
#include "pipeline/cloud/outlier_removal.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/model/scenario.hpp"
#include "pipeline/pose/patient_poses.hpp"
#include "pipeline/registration/view_registration.hpp"
#include "pipeline/segmentation/segmentation.hpp"

namespace tb::model {

struct ReconstructOptions {
  pose::PoseParams pose;
  pairing::PairingParams pairing;
  seg::SegmentationParams segmentation;
  cloud::BilateralParams bilateral;
  cloud::ClosingParams closing;
  cloud::GrabCutParams grabcut;
  cloud::OutlierParams outliers_whole;    // k = 100 (thesis §4.4.3)
  cloud::OutlierParams outliers_segment;  // k = 25
  reg::CoarseParams coarse;
  ReconstructOptions() { outliers_segment.k = 25; }
};

struct View {
  std::int64_t depth_frame_id = -1;
  std::int64_t color_frame_id = -1;  // -1: no color frame within the pairing gap
  cv::Mat rpc_mask, wpc_mask;        // CV_8UC1 at depth size
  cloud::ViewCloud rpc, wpc;         // in the view's depth camera frame
  // Automatic poses with a yaw rule (pose::LateralRule Yaw, LevelYaw): the pose's yaw estimate.
  std::optional<double> yaw_estimate_deg;
};

struct LateralResult {
  reg::ViewRegistration registration;
  std::optional<double> rotation_error_deg, translation_error_mm;  // with ground truth (frames.csv)
  // The same errors after the pre-alignment and after the coarse stage: where a failure starts.
  std::optional<double> pre_rotation_error_deg, pre_translation_error_mm;
  std::optional<double> coarse_rotation_error_deg, coarse_translation_error_mm;
};

struct Reconstruction {
  std::string status = "ok";  // ok | failed
  std::string message;
  std::string notes;          // what a stage decided for itself on an ok run (BL estimated, ...)
  std::array<View, 3> views;  // io::kViews order: L, F, R
  LateralResult left, right;
  cloud::ViewCloud model;  // in the frontal depth camera frame
  // The model's points by view, in its order: wPC_F's, then the left cut's, then the right's.
  std::array<std::size_t, 3> model_view_points{};  // frontal, left, right
  double time_poses_ms = 0, time_segmentation_ms = 0, time_clouds_ms = 0, time_registration_ms = 0,
         time_model_ms = 0;
};

// The clouds and color alignments already made for one patient, shared between scenarios whose
// steps agree: S2, S3 and S4 make the same wPC clouds from the same frames and masks, and the
// same aligned color images. Keyed by the frames, a fingerprint of the mask and the steps, so a
// hit is the same computation — provided one cache serves one patient and one set of
// ReconstructOptions, as the runner's does. Thread-safe: a second caller of a key that is being
// computed waits for that result (or its exception) instead of computing it again.
class ViewCache {
 public:
  cloud::ViewCloud cloud(const std::string& key, const std::function<cloud::ViewCloud()>& make);
  // The returned image shares its pixels with the cache: read it, never write it.
  cv::Mat aligned(const std::string& key, const std::function<cv::Mat()>& make);

 private:
  template <class T>
  T get(std::map<std::string, std::shared_future<T>>& table, const std::string& key,
        const std::function<T()>& make);
  std::mutex mutex_;
  std::map<std::string, std::shared_future<cloud::ViewCloud>> clouds_;
  std::map<std::string, std::shared_future<cv::Mat>> aligned_;
};

// `poses`: the patient's pose selection when the caller already has it (the runner shares it).
// Data errors (a file that cannot be read) throw io::DatasetError; a stage that cannot go on
// (no person, no torso edge, ...) returns status failed with the stage's message.
Reconstruction reconstruct(const io::Patient& patient, const Scenario& scenario,
                           const reg::Method& fine, const ReconstructOptions& options,
                           const pose::PatientPoses* poses = nullptr);

// The two halves of reconstruct(), for callers that register the same views with several
// methods (the clouds are made once): steps 1-3 (poses, segmentation, clouds), then steps 4-5
// (registration, model) on a copy of those views.
// `cache`: clouds shared with the patient's other scenarios (the runner's), or none.
Reconstruction prepare_views(const io::Patient& patient, const Scenario& scenario,
                             const ReconstructOptions& options,
                             const pose::PatientPoses* poses = nullptr, ViewCache* cache = nullptr);
// Step 4's part that does not depend on the fine method: the pre-alignments and the coarse
// stage of both lateral views, {left, right}, and its time (pre-alignment included).
struct RegistrationStart {
  std::array<reg::CoarseStart, 2> sides;
  double time_ms = 0.0;
};
RegistrationStart start_registration(const Reconstruction& views,
                                     const ReconstructOptions& options);
// The lateral views' pre-rotations, {left, right}: coarse.pre_rotation_deg, or with
// coarse.pre_rotation_from_yaw each view's yaw estimate where its pose has one.
std::array<double, 2> pre_rotations(const Reconstruction& views, const reg::CoarseParams& coarse);
// `start`: start_registration(views, options), shared by the callers that register the same
// views with several methods; none: computed here. Each cell's time_registration_ms counts it.
Reconstruction register_and_merge(const io::Patient& patient, Reconstruction views,
                                  const reg::Method& fine, const ReconstructOptions& options,
                                  const RegistrationStart* start = nullptr);

// The true T_frontal_lateral of the left and right views of `r` (their depth frames' poses in
// the patient's frames.csv); empty without frames.csv or for a frame not in it.
std::array<std::optional<Eigen::Matrix4d>, 2> true_lateral_motions(const io::Patient& patient,
                                                                   const Reconstruction& r);

// The 3D data generation of one view's cloud (§4.4) with the scenario's steps.
cloud::ViewCloud make_cloud(const cv::Mat& depth_mm, const cv::Mat& mask,
                            const cv::Mat& aligned_bgr, const io::Calibration& calibration,
                            const CloudSteps& steps, const ReconstructOptions& options,
                            bool whole_view);

}  // namespace tb::model
