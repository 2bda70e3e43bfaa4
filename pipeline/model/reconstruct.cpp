#include "pipeline/model/reconstruct.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "eval/transform_error.hpp"
#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/hash.hpp"
#include "pipeline/segmentation/vertical_cut.hpp"

namespace tb::model {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// The color frame nearest in time to a depth frame, within the pairing gap; -1 when none.
std::ptrdiff_t nearest_color(const io::Patient& p, std::size_t depth_index, double max_gap_ms) {
  const auto t = p.depth_frames()[depth_index].timestamp_ms;
  std::ptrdiff_t best = -1;
  double gap = max_gap_ms;
  for (std::size_t c = 0; c < p.color_frames().size(); ++c) {
    const double g = std::abs(static_cast<double>(p.color_frames()[c].timestamp_ms - t));
    if (g <= gap) {
      gap = g;
      best = static_cast<std::ptrdiff_t>(c);
    }
  }
  return best;
}

// The errors of the final, pre-aligned and coarse estimates against the true motion.
void set_errors(LateralResult& lr, const Eigen::Matrix4d& T_true, const Eigen::Vector3d& centre) {
  const reg::ViewRegistration& v = lr.registration;
  const eval::TransformError e = eval::transform_error_at(v.T_frontal_lateral, T_true, centre);
  const eval::TransformError ep = eval::transform_error_at(v.T_pre, T_true, centre);
  const eval::TransformError ec =
      eval::transform_error_at(v.coarse.ok() ? v.coarse.T_target_source : v.T_pre, T_true, centre);
  lr.rotation_error_deg.emplace(e.rotation_deg);
  lr.translation_error_mm.emplace(e.translation_mm);
  lr.pre_rotation_error_deg.emplace(ep.rotation_deg);
  lr.pre_translation_error_mm.emplace(ep.translation_mm);
  lr.coarse_rotation_error_deg.emplace(ec.rotation_deg);
  lr.coarse_translation_error_mm.emplace(ec.translation_mm);
}

// A cache key's part for a mask: its size and a fingerprint of its pixels.
std::string mask_key(const cv::Mat& mask) {
  std::uint64_t h = io::kFnv1aOffset;
  for (int y = 0; y < mask.rows; ++y) h = io::fnv1a64(mask.ptr(y), mask.cols * mask.elemSize(), h);
  return fmt::format("{}x{}:{:016x}", mask.cols, mask.rows, h);
}

std::string steps_key(const CloudSteps& s) {
  return fmt::format("b{}c{}g{}o{}", int{s.bilateral}, int{s.closing}, int{s.grabcut},
                     int{s.outlier_removal});
}

}  // namespace

template <class T>
T ViewCache::get(std::map<std::string, std::shared_future<T>>& table, const std::string& key,
                 const std::function<T()>& make) {
  std::shared_future<T> made;
  std::promise<T> promise;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = table.find(key);
    if (it != table.end()) {
      made = it->second;
    } else {
      table.emplace(key, promise.get_future().share());
    }
  }
  if (made.valid()) return made.get();  // waits, outside the lock, if still being made
  try {
    T value = make();
    promise.set_value(value);
    return value;
  } catch (...) {
    promise.set_exception(std::current_exception());
    throw;
  }
}

cloud::ViewCloud ViewCache::cloud(const std::string& key,
                                  const std::function<cloud::ViewCloud()>& make) {
  return get(clouds_, key, make);
}

cv::Mat ViewCache::aligned(const std::string& key, const std::function<cv::Mat()>& make) {
  return get(aligned_, key, make);
}

cloud::ViewCloud make_cloud(const cv::Mat& depth, const cv::Mat& mask, const cv::Mat& aligned,
                            const io::Calibration& calib, const CloudSteps& steps,
                            const ReconstructOptions& o, bool whole_view) {
  cv::Mat d = cv::Mat::zeros(depth.size(), depth.type());
  depth.copyTo(d, mask);
  if (steps.bilateral) d = cloud::bilateral_filter_depth(d, o.bilateral);
  if (steps.closing) d = cloud::close_depth_holes(d, mask, o.closing);
  if (steps.grabcut && !aligned.empty()) {
    const cv::Mat fg = cloud::grabcut_refine(aligned, d > 0, o.grabcut);
    d.setTo(0, fg == 0);
  }
  cloud::ViewCloud c = cloud::back_project(d, cv::Mat(), calib, aligned);
  if (steps.outlier_removal)
    c = cloud::select(
        c, cloud::statistical_outliers_keep(c, whole_view ? o.outliers_whole : o.outliers_segment));
  return c;
}

Reconstruction prepare_views(const io::Patient& patient, const Scenario& sc,
                             const ReconstructOptions& o, const pose::PatientPoses* given_poses,
                             ViewCache* cache) {
  Reconstruction r;
  auto fail = [&](const std::string& message) {
    r.status = "failed";
    r.message = message;
    return r;
  };
  // 1. Poses.
  auto t = Clock::now();
  std::array<std::size_t, 3> index{};
  if (sc.poses == Source::Manual) {
    if (!patient.has_pose_annotations()) return fail("manual poses: no annotations/poses.yaml");
    const io::PoseAnnotations a = patient.read_pose_annotations();
    if (!a.manual)
      return fail("manual poses: " + patient.paths().poses_yaml.string() +
                  " has no `manual` picks");
    for (const io::View v : io::kViews) {
      const auto i = patient.depth_index((*a.manual)[static_cast<std::size_t>(v)]);
      if (!i) return fail(std::string("manual ") + io::view_key(v) + " pick is not a depth frame");
      index[static_cast<std::size_t>(v)] = *i;
    }
  } else {
    pose::PatientPoses computed;
    if (!given_poses) computed = pose::select_patient_poses(patient, o.pose, o.pairing);
    const pose::PatientPoses& p = given_poses ? *given_poses : computed;
    if (!p.selection.ok())
      return fail(std::string("pose selection: ") + pose::to_string(p.selection.status) + ": " +
                  p.selection.message);
    index = p.depth_index;
    if (!p.selection.yaw_deg.empty()) {
      for (const std::size_t k : {std::size_t{0}, std::size_t{2}})
        r.views[k].yaw_estimate_deg = p.selection.yaw_deg[p.selection.index[k]];
    }
  }
  r.time_poses_ms = ms_since(t);

  // 2. Segmentation (depth maps).
  t = Clock::now();
  std::array<cv::Mat, 3> depth, aligned;
  for (const io::View v : io::kViews) {
    const auto k = static_cast<std::size_t>(v);
    depth[k] = patient.read_depth(index[k]);
    r.views[k].depth_frame_id = patient.depth_frames()[index[k]].id;
    if (cv::countNonZero(depth[k]) == 0) {
      return fail(patient.depth_frames()[index[k]].path.string() + ": the " +
                  io::view_key(io::kViews[k]) +
                  " view's depth frame holds no depth (every pixel is 0); pick another frame " +
                  "in annotations/poses.yaml");
    }
  }
  if (sc.segmentation == Source::Manual) {
    if (sc.poses != Source::Manual)
      return fail(
          "manual segmentation needs manual poses (the masks are drawn on the manual picks)");
    for (const char* m : {"rPC_F", "rPC_L", "rPC_R", "wPC_F"}) {
      if (!patient.has_mask(m))
        return fail(std::string("manual segmentation: no annotations/masks/") + m + ".png");
    }
    r.views[0].rpc_mask = patient.read_mask("rPC_L");
    r.views[1].rpc_mask = patient.read_mask("rPC_F");
    r.views[2].rpc_mask = patient.read_mask("rPC_R");
    r.views[1].wpc_mask = patient.read_mask("wPC_F");
  } else {
    const seg::FrontalSegmentation f =
        seg::segment_frontal(depth[1], patient.calibration().depth.fy, o.segmentation);
    if (!f.ok()) return fail("segmentation (frontal): " + f.message);
    if (!f.message.empty()) r.notes = "segmentation (frontal): " + f.message;
    r.views[1].rpc_mask = f.rpc;
    r.views[1].wpc_mask = f.wpc;
    for (const std::size_t k : {std::size_t{0}, std::size_t{2}}) {
      const seg::LateralSegmentation l =
          seg::segment_lateral(depth[k], k == 0 ? seg::LateralView::Left : seg::LateralView::Right,
                               f.top, f.bottom, o.segmentation);
      if (!l.ok())
        return fail(std::string("segmentation (") + io::view_key(io::kViews[k]) +
                    "): " + l.message);
      r.views[k].rpc_mask = l.rpc;
    }
  }
  // wPC of the lateral views: the whole foreground; the vertical cut trims it in 3D later.
  for (const std::size_t k : {std::size_t{0}, std::size_t{2}}) {
    r.views[k].wpc_mask = pose::depth_foreground(depth[k], o.segmentation.foreground).mask;
  }
  r.time_segmentation_ms = ms_since(t);

  // 3. Clouds (3D data generation, with the scenario's steps).
  t = Clock::now();
  for (const io::View v : io::kViews) {
    const auto k = static_cast<std::size_t>(v);
    const auto c = nearest_color(patient, index[k], o.pairing.max_gap_ms);
    View& view = r.views[k];
    const std::string frames = fmt::format("d{}/c{}", view.depth_frame_id, c);
    if (c < 0 && (sc.rpc.grabcut || sc.wpc.grabcut)) {
      // Said in the row: without a colour frame GrabCut cannot run and the view is uncoloured.
      r.notes += fmt::format(
          "{}no colour frame within {:g} ms of depth frame {} ({} view): "
          "GrabCut skipped, the view uncoloured",
          r.notes.empty() ? "" : "; ", o.pairing.max_gap_ms, view.depth_frame_id, io::view_key(v));
    }
    if (c >= 0) {
      view.color_frame_id = patient.color_frames()[static_cast<std::size_t>(c)].id;
      auto align = [&] {
        return cloud::align_color_to_depth(
            depth[k], patient.read_color(static_cast<std::size_t>(c)), patient.calibration());
      };
      aligned[k] = cache ? cache->aligned(frames, align) : align();
    }
    auto cloud_of = [&](const cv::Mat& mask, const CloudSteps& steps, bool whole) {
      auto make = [&] {
        return make_cloud(depth[k], mask, aligned[k], patient.calibration(), steps, o, whole);
      };
      if (!cache) return make();
      return cache->cloud(
          fmt::format("{}/{}/{}/{}", frames, mask_key(mask), steps_key(steps), whole ? "w" : "r"),
          make);
    };
    view.rpc = cloud_of(view.rpc_mask, sc.rpc, false);
    view.wpc = cloud_of(view.wpc_mask, sc.wpc, true);
    if (view.rpc.size() < 3) {
      return fail(fmt::format(
          "{}: the {} view's registration cloud holds {} points (its mask covers no valid depth)",
          patient.depth_frames()[index[k]].path.string(), io::view_key(v), view.rpc.size()));
    }
  }
  r.time_clouds_ms = ms_since(t);
  return r;
}

std::array<std::optional<Eigen::Matrix4d>, 2> true_lateral_motions(const io::Patient& patient,
                                                                   const Reconstruction& r) {
  std::array<std::optional<Eigen::Matrix4d>, 2> out;
  if (!std::filesystem::exists(patient.paths().frames_csv)) return out;
  const auto truth = io::read_frame_truth(patient.paths().frames_csv);
  auto pose_of = [&](std::int64_t id) -> const Eigen::Matrix4d* {
    for (const auto& row : truth) {
      if (row.frame_id == id) return &row.T_camera_body;
    }
    return nullptr;
  };
  const Eigen::Matrix4d* Tf = pose_of(r.views[1].depth_frame_id);
  for (const std::size_t k : {std::size_t{0}, std::size_t{2}}) {
    const Eigen::Matrix4d* Tl = pose_of(r.views[k].depth_frame_id);
    // The torso's true motion between the views: T_frontal_lateral = T_cam_body(F)
    // T_cam_body(L)^-1.
    if (Tf && Tl) out[k / 2] = *Tf * Tl->inverse();
  }
  return out;
}

std::array<double, 2> pre_rotations(const Reconstruction& r, const reg::CoarseParams& c) {
  std::array<double, 2> out{c.pre_rotation_deg, c.pre_rotation_deg};
  if (!c.pre_rotation_from_yaw) return out;
  for (const std::size_t k : {std::size_t{0}, std::size_t{2}})
    if (r.views[k].yaw_estimate_deg) out[k / 2] = *r.views[k].yaw_estimate_deg;
  return out;
}

RegistrationStart start_registration(const Reconstruction& r, const ReconstructOptions& o) {
  const auto t = Clock::now();
  RegistrationStart s;
  const auto pre = reg::choose_pre_alignments(r.views[0].rpc, r.views[2].rpc, r.views[1].rpc,
                                              pre_rotations(r, o.coarse), o.coarse.sides);
  s.sides[0] = reg::coarse_register(r.views[0].rpc, r.views[1].rpc, o.coarse, pre[0]);
  s.sides[1] = reg::coarse_register(r.views[2].rpc, r.views[1].rpc, o.coarse, pre[1]);
  if (o.coarse.best_of_pre_rotations && r.views[0].yaw_estimate_deg &&
      r.views[2].yaw_estimate_deg) {
    // The other start: the yaw estimate when the first used the fixed angle, and back.
    reg::CoarseParams other = o.coarse;
    other.pre_rotation_from_yaw = !o.coarse.pre_rotation_from_yaw;
    const auto pre2 = reg::choose_pre_alignments(r.views[0].rpc, r.views[2].rpc, r.views[1].rpc,
                                                 pre_rotations(r, other), o.coarse.sides);
    for (const std::size_t k : {std::size_t{0}, std::size_t{1}}) {
      reg::CoarseStart c =
          reg::coarse_register(r.views[2 * k].rpc, r.views[1].rpc, o.coarse, pre2[k]);
      if (c.ok && c.fit_rms_mm < s.sides[k].fit_rms_mm) s.sides[k] = std::move(c);
    }
  }
  s.time_ms = ms_since(t);
  return s;
}

Reconstruction register_and_merge(const io::Patient& patient, Reconstruction r,
                                  const reg::Method& fine, const ReconstructOptions& o,
                                  const RegistrationStart* start) {
  if (r.status != "ok") return r;
  // 4. Registration of each lateral view to the frontal one.
  std::optional<RegistrationStart> own;
  if (!start) start = &own.emplace(start_registration(r, o));
  auto t = Clock::now();
  r.left.registration = reg::register_lateral_from(start->sides[0], r.views[0].rpc, fine);
  r.right.registration = reg::register_lateral_from(start->sides[1], r.views[2].rpc, fine);
  r.time_registration_ms = start->time_ms + ms_since(t);
  const auto truth = true_lateral_motions(patient, r);
  for (const std::size_t k : {std::size_t{0}, std::size_t{2}}) {
    // The translation error is measured at the lateral registration cloud's centroid.
    if (truth[k / 2]) {
      set_errors(k == 0 ? r.left : r.right, *truth[k / 2],
                 r.views[k].rpc.centroid().cast<double>());
    }
  }

  // 5. The model: wPC_F, and each lateral wPC transformed and cut at the frontal cloud's mean x.
  t = Clock::now();
  r.model = r.views[1].wpc;
  r.model_view_points = {r.model.points.size(), 0, 0};
  const double x_cut = seg::mean_x(r.views[1].wpc.points);
  for (const LateralResult* lr : {&r.left, &r.right}) {
    const cloud::ViewCloud& w = lr == &r.left ? r.views[0].wpc : r.views[2].wpc;
    const cloud::ViewCloud moved = reg::transformed(w, lr->registration.T_frontal_lateral);
    const cloud::ViewCloud cut = cloud::select(moved, seg::vertical_cut(moved.points, x_cut));
    r.model.points.insert(r.model.points.end(), cut.points.begin(), cut.points.end());
    r.model_view_points[lr == &r.left ? 1 : 2] = cut.points.size();
    if (!r.model.rgb.empty() && cut.rgb.size() == cut.points.size()) {
      r.model.rgb.insert(r.model.rgb.end(), cut.rgb.begin(), cut.rgb.end());
    } else {
      r.model.rgb.clear();
    }
  }
  r.model.normals.clear();
  r.model.pixels.clear();  // a merge of three frames has no single pixel grid
  r.model.grid = {};
  r.time_model_ms = ms_since(t);
  if (!r.left.registration.fine.ok() || !r.right.registration.fine.ok()) {
    r.status = "failed";
    r.message =
        "registration: " + (r.left.registration.fine.ok() ? r.right.registration.fine.message
                                                          : r.left.registration.fine.message);
  }
  return r;
}

Reconstruction reconstruct(const io::Patient& patient, const Scenario& sc, const reg::Method& fine,
                           const ReconstructOptions& o, const pose::PatientPoses* poses) {
  return register_and_merge(patient, prepare_views(patient, sc, o, poses), fine, o);
}

}  // namespace tb::model
