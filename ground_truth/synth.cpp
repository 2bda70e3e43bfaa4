#include "ground_truth/synth.hpp"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "ground_truth/body_params.hpp"
#include "ground_truth/math_util.hpp"
#include "ground_truth/motion.hpp"
#include "ground_truth/phantom.hpp"
#include "ground_truth/render.hpp"
#include "ground_truth/variation.hpp"
#include "pipeline/io/annotations.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/frames.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::gt {
namespace {

namespace fs = std::filesystem;

// Random streams of one patient (Rng::derive's second key).
enum Stream : std::uint64_t {
  kBody = 1,
  kScene,
  kMotion,
  kTiming,
  kDepthNoise,
  kColorNoise,
  kAnnotator,
  kReference,
  kVariation,  // the diverse preset's draws only, so the other presets' streams do not move
  kHdPhoto,    // the HD photos' noise (added last: the streams before it do not move)
};

struct Frame {
  std::string id_text;
  std::int64_t timestamp_ms = 0;
  double content_time_s = 0.0;  // the instant the image shows (a repeat shows an earlier one)
  bool repeat = false;
};

// Timestamps of one stream at `rate`, with jitter, drops and repeats, until `count` frames exist
// (count > 0) or the time passes `until_ms`.
std::vector<Frame> make_stream(Rng& rng, const StreamParams& s, double t0_ms, double origin_ms,
                               int count, double until_ms, int& dropped, int& repeated) {
  std::vector<Frame> out;
  const double period = 1000.0 / s.rate_hz;
  std::int64_t last_ts = -1;
  for (int k = 0;; ++k) {
    const double nominal = t0_ms + k * period;
    if (count > 0 ? static_cast<int>(out.size()) >= count : nominal > until_ms) break;
    if (k > 0 && rng.chance(s.drop_probability)) {
      ++dropped;
      continue;
    }
    const double jitter =
        std::clamp(rng.normal(0.0, s.jitter_ms), -3.0 * s.jitter_ms, 3.0 * s.jitter_ms);
    std::int64_t ts = std::llround(nominal + jitter);
    ts = std::max(ts, last_ts + 1);
    last_ts = ts;
    Frame f;
    f.timestamp_ms = ts;
    f.content_time_s = (static_cast<double>(ts) - origin_ms) / 1000.0;
    if (!out.empty() && rng.chance(s.repeat_probability)) {
      f.repeat = true;
      f.content_time_s = out.back().content_time_s;
      ++repeated;
    }
    out.push_back(f);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::string n = std::to_string(i);
    out[i].id_text = std::string(n.size() < 5 ? 5 - n.size() : 0, '0') + n;
  }
  return out;
}

// Annotator-like boundary noise: warps a mask by a smooth random displacement field (about
// ±sigma px, correlated over `cell` px), then smooths the outline as a hand-drawn contour is.
cv::Mat annotate(const cv::Mat& truth, Rng& rng, double sigma_px, int cell = 16) {
  const int gw = truth.cols / cell + 2, gh = truth.rows / cell + 2;
  cv::Mat gx(gh, gw, CV_32F), gy(gh, gw, CV_32F);
  for (int y = 0; y < gh; ++y) {
    for (int x = 0; x < gw; ++x) {
      gx.at<float>(y, x) = static_cast<float>(rng.normal() * sigma_px);
      gy.at<float>(y, x) = static_cast<float>(rng.normal() * sigma_px);
    }
  }
  cv::Mat mx, my;
  cv::resize(gx, mx, cv::Size(gw * cell, gh * cell), 0, 0, cv::INTER_CUBIC);
  cv::resize(gy, my, cv::Size(gw * cell, gh * cell), 0, 0, cv::INTER_CUBIC);
  mx = mx(cv::Rect(0, 0, truth.cols, truth.rows)).clone();
  my = my(cv::Rect(0, 0, truth.cols, truth.rows)).clone();
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      mx.at<float>(y, x) += static_cast<float>(x);
      my.at<float>(y, x) += static_cast<float>(y);
    }
  }
  cv::Mat warped;
  cv::remap(truth, warped, mx, my, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  cv::morphologyEx(warped, warped, cv::MORPH_OPEN, k);
  cv::morphologyEx(warped, warped, cv::MORPH_CLOSE, k);
  return warped;
}

cv::Mat mask_where(const cv::Mat& labels, bool (*keep)(std::uint8_t)) {
  cv::Mat m(labels.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < labels.rows; ++y) {
    for (int x = 0; x < labels.cols; ++x) {
      if (keep(labels.at<std::uint8_t>(y, x))) m.at<std::uint8_t>(y, x) = 255;
    }
  }
  return m;
}

bool whole_view(std::uint8_t l) {
  return l != 0 && l != static_cast<std::uint8_t>(BodyPart::ArmLeft) &&
         l != static_cast<std::uint8_t>(BodyPart::ArmRight);
}

cv::Mat to_label_image(const RenderOutput& r) {
  cv::Mat m(r.height, r.width, CV_8UC1);
  std::copy(r.label.begin(), r.label.end(), m.data);
  return m;
}

// The thesis's manual masks were drawn in 3D, by removing points from the view's cloud, and then
// turned into depth masks (§5.2): a mask pixel is a point the sensor measured on the body. This
// marks the pixels of `measured` whose depth lies within `tolerance_mm` of the body's true depth
// in `seen`, at the pixel or at one up to `wander_px` away (the sensor's edges wander by a pixel
// or two). Holes, the wall and the flying pixels between body and wall are not points of the
// body.
cv::Mat measured_on_body(const cv::Mat& measured, const RenderOutput& seen, float tolerance_mm,
                         int wander_px) {
  cv::Mat out(measured.size(), CV_8UC1, cv::Scalar(0));
  auto near_body = [&](int x, int y, float z) {
    for (int w = std::max(0, y - wander_px); w <= std::min(measured.rows - 1, y + wander_px); ++w) {
      for (int u = std::max(0, x - wander_px); u <= std::min(measured.cols - 1, x + wander_px);
           ++u) {
        const std::size_t k = seen.index(u, w);
        if (seen.label[k] != 0 && std::abs(z - seen.z[k]) <= tolerance_mm) return true;
      }
    }
    return false;
  };
  for (int y = 0; y < measured.rows; ++y) {
    for (int x = 0; x < measured.cols; ++x) {
      const float z = measured.at<std::uint16_t>(y, x);
      if (z > 0.0f && near_body(x, y, z)) out.at<std::uint8_t>(y, x) = 255;
    }
  }
  return out;
}

// Picks the frame an annotator would: the one nearest `target_yaw` inside the interval, give or
// take a couple of frames of human imprecision.
std::int64_t pick(const std::vector<io::FrameTruth>& truth, const io::FrameInterval& iv,
                  double target_yaw, Rng& rng) {
  std::int64_t best = iv.first;
  double best_d = 1e9;
  for (const auto& t : truth) {
    if (!iv.contains(t.frame_id)) continue;
    const double d = std::abs(t.yaw_deg - target_yaw);
    if (d < best_d) {
      best_d = d;
      best = t.frame_id;
    }
  }
  return std::clamp<std::int64_t>(best + rng.uniform_int(-2, 2), iv.first, iv.last);
}

io::FrameInterval interval_of(const std::vector<io::FrameTruth>& truth, double lo, double hi) {
  io::FrameInterval iv{-1, -1};
  for (const auto& t : truth) {
    if (t.yaw_deg < lo || t.yaw_deg > hi) continue;
    if (iv.first < 0) iv.first = t.frame_id;
    iv.last = t.frame_id;
  }
  if (iv.first < 0)
    throw std::runtime_error("synthetic turn never reaches the yaw range of a pose");
  return iv;
}

Eigen::Matrix4d random_rigid(Rng& rng) {
  const Eigen::Vector3d axis =
      Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(rng.uniform(-kPi, kPi), axis).toRotationMatrix();
  T.topRightCorner<3, 1>() =
      Eigen::Vector3d(rng.uniform(-500, 500), rng.uniform(-500, 500), rng.uniform(-500, 500));
  return T;
}

// The operator sets the camera so that the whole patient stays in the frame while she turns
// (protocol, appendix A): when the sampled distance would let her elbows or hips reach a side
// border (a patient with her elbows out can span 0.9 m), the camera moves back just enough,
// with a margin (25 mm), checked on the posed body at 24 instants of the turn.
void fit_in_frame(SceneParams& scene, const Phantom& phantom, const Motion& motion,
                  const io::Intrinsics& depth, double duration_ms, double margin_mm = 25.0) {
  const double tan_left = depth.cx / depth.fx, tan_right = (depth.width - depth.cx) / depth.fx;
  const Eigen::Matrix4d T_depth_world = T_world_depth_camera(scene).inverse();
  double back = 0.0;
  for (int k = 0; k < 24; ++k) {
    const double t = duration_ms / 1000.0 * k / 23.0;
    const BodyMesh mesh = phantom.pose(motion.state(t));
    const Eigen::Matrix4d T = T_depth_world * motion.T_world_body(t);
    for (const auto& v : mesh.vertices) {
      const Eigen::Vector3d p = (T * v.cast<double>().homogeneous()).head<3>();
      if (p.z() <= 0.0) continue;
      const double need =
          (p.x() < 0.0 ? (-p.x() + margin_mm) / tan_left : (p.x() + margin_mm) / tan_right) - p.z();
      back = std::max(back, need);
    }
  }
  scene.camera_distance_mm += back;
}

// ground_truth/breasts.yaml: the reference's exact breast measures (issue #21,
// docs/clinical.md), in reference.ply's frame; the base thinned to at most 120 points.
void write_breast_truth(const fs::path& file, const Phantom& phantom, double phase, double twist,
                        const Eigen::Matrix4d& T_reference_body) {
  const auto truth = phantom.breast_truth(phase, twist);
  const Eigen::Matrix3d R = T_reference_body.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_reference_body.topRightCorner<3, 1>();
  const auto point = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = R * p + t;
    return "[" + io::shortest(q.x()) + ", " + io::shortest(q.y()) + ", " + io::shortest(q.z()) +
           "]";
  };
  const Eigen::Vector3d up = R * Eigen::Vector3d::UnitY();
  std::string y =
      "# The reference's exact breast measures, in reference.ply's frame (mm), from the phantom\n"
      "# (docs/clinical.md). up: the body's vertical; fold_height_mm: the lowest point of the\n"
      "# base (the infra-mammary fold) above the floor; treatment: none, lumpectomy or\n"
      "# mastectomy; base: the footprint's edge, in order.\n";
  y += "up: [" + io::shortest(up.x()) + ", " + io::shortest(up.y()) + ", " + io::shortest(up.z()) +
       "]\nsternal_notch: " + point(phantom.sternal_notch()) + "\n";
  for (int side = 0; side < 2; ++side) {
    const auto& b = truth[static_cast<std::size_t>(side)];
    y += std::string(side == 0 ? "left" : "right") +
         ":\n  volume_mm3: " + io::shortest(b.volume_mm3) + "\n  nipple: " + point(b.nipple) +
         "\n  fold_height_mm: " + io::shortest(b.fold_y_mm) + "\n  treatment: " +
         (b.treatment == Treatment::Lumpectomy   ? "lumpectomy"
          : b.treatment == Treatment::Mastectomy ? "mastectomy"
                                                 : "none") +
         "\n  base:\n";
    const std::size_t step = std::max<std::size_t>(1, (b.base.size() + 119) / 120);
    for (std::size_t i = 0; i < b.base.size(); i += step) y += "    - " + point(b.base[i]) + "\n";
  }
  io::write_text_file(file, y);
}

// The HD photos (docs/color.md): what the thesis's 2D HD camera took at each pick, from beside
// the Kinect colour camera at twice its resolution, under even light (the albedo exposed once,
// with the sensor's noise), with the body's mask where the model lies (torso, breasts, abdomen)
// and the camera's intrinsics.
void write_hd_photos(const io::PatientPaths& paths, const Phantom& phantom, const Motion& motion,
                     const io::PoseAnnotations& poses, const std::vector<Frame>& depth,
                     const io::Calibration& calib, const Eigen::Matrix4d& T_color_world,
                     BodyMesh& mesh, Rng noise) {
  io::Intrinsics hd = calib.color;
  hd.width *= 2;
  hd.height *= 2;
  hd.fx *= 2.0;
  hd.fy *= 2.0;
  hd.cx = 2.0 * hd.cx + 0.5;
  hd.cy = 2.0 * hd.cy + 0.5;
  const io::CameraModel camera(hd);
  fs::create_directories(paths.hd_dir);
  RenderOutput seen;
  for (const io::View v : {io::View::Left, io::View::Frontal, io::View::Right}) {
    const auto& f = depth[static_cast<std::size_t>((*poses.manual)[static_cast<int>(v)])];
    phantom.pose(motion.state(f.content_time_s), mesh);
    seen.reset(hd.width, hd.height);
    rasterize(mesh, T_color_world * motion.T_world_body(f.content_time_s), camera, seen, true);
    cv::Mat photo(hd.height, hd.width, CV_8UC3, cv::Scalar(96, 96, 96));
    cv::Mat mask = cv::Mat::zeros(hd.height, hd.width, CV_8UC1);
    for (int y = 0; y < hd.height; ++y) {
      for (int x = 0; x < hd.width; ++x) {
        const std::size_t i = seen.index(x, y);
        if (seen.label[i] == 0) continue;
        auto& px = photo.at<cv::Vec3b>(y, x);
        for (int c = 0; c < 3; ++c)
          px[2 - c] = cv::saturate_cast<std::uint8_t>(seen.albedo[i][static_cast<std::size_t>(c)] +
                                                      noise.normal(0.0, 1.5));
        const auto part = static_cast<BodyPart>(seen.label[i]);
        if (part == BodyPart::TorsoRigid || part == BodyPart::BreastLeft ||
            part == BodyPart::BreastRight || part == BodyPart::Abdomen)
          mask.at<std::uint8_t>(y, x) = 255;
      }
    }
    const std::string name = io::view_key(v);
    io::write_color_image(paths.hd_photo(name), photo);
    io::write_mask_png(paths.hd_mask(name), mask);
  }
  io::write_text_file(
      paths.hd_dir / "calibration.yaml",
      "# The HD camera: beside the Kinect colour camera (T_color_hd the identity), twice its\n"
      "# resolution; the photos are left.png, frontal.png, right.png at the manual picks, and\n"
      "# their *_mask.png the body where the model lies.\nwidth: " +
          std::to_string(hd.width) + "\nheight: " + std::to_string(hd.height) +
          "\nfx: " + io::shortest(hd.fx) + "\nfy: " + io::shortest(hd.fy) +
          "\ncx: " + io::shortest(hd.cx) + "\ncy: " + io::shortest(hd.cy) + "\n");
}

// The stress preset's partial references: the vertices outside the coverage dropped, with the
// triangles that use them (in the body frame: y up from the floor, x to her left).
void crop_reference(const Variation& v, const Phantom& phantom, BodyMesh& ref) {
  if (v.reference == ReferenceCoverage::Full) return;
  std::vector<std::int64_t> index(ref.vertices.size(), -1);
  BodyMesh out;
  for (std::size_t i = 0; i < ref.vertices.size(); ++i) {
    const Eigen::Vector3f& p = ref.vertices[i];
    bool keep = true;
    switch (v.reference) {
      case ReferenceCoverage::Full:
        break;
      case ReferenceCoverage::TorsoOnly:
        keep = p.y() >= 0.53 * phantom.height() && p.y() <= phantom.y_shoulder();
        break;
      case ReferenceCoverage::CroppedAtFold:
        keep = p.y() >= phantom.y_imf() - 15.0;
        break;
      case ReferenceCoverage::MissingSide:
        keep = v.missing_left ? p.x() <= 40.0f : p.x() >= -40.0f;
        break;
    }
    if (!keep) continue;
    index[i] = static_cast<std::int64_t>(out.vertices.size());
    out.vertices.push_back(p);
    out.normals.push_back(ref.normals[i]);
    out.albedo.push_back(ref.albedo[i]);
    if (i < ref.labels.size()) out.labels.push_back(ref.labels[i]);
  }
  for (const auto& f : ref.faces) {
    const std::int64_t a = index[static_cast<std::size_t>(f[0])],
                       b = index[static_cast<std::size_t>(f[1])],
                       c = index[static_cast<std::size_t>(f[2])];
    if (a < 0 || b < 0 || c < 0) continue;
    out.faces.emplace_back(static_cast<int>(a), static_cast<int>(b), static_cast<int>(c));
  }
  ref = std::move(out);
}

}  // namespace

const std::vector<Preset>& presets() {
  static const std::vector<Preset> kPresets = {
      {"thesis7", 7, 330, 630, "London", "T7_",
       "7 patients, 330-630 frames (like the London set of thesis table B.1)"},
      {"independent23", 23, 250, 670, "London", "I23_",
       "23 patients, 250-670 frames (like thesis table B.2)"},
      {"ci", 3, 220, 280, "CI", "CI_", "3 short patients for the test suite"},
      {"diverse", 36, 40, 700, "Diverse", "DV_",
       "36 patients, 40-700 frames: four arm-posture families, camera 0.8-1.3 m at three "
       "heights and +-10 deg pitch, turns of 150-200 deg, BMI 18-40, cups AA-G, clothes and "
       "furniture (docs/generator.md)",
       true},
      {"dev", 16, 40, 700, "Dev", "DEV_",
       "16 patients drawn like diverse but never the same ones: the front end's tuning set "
       "beside thesis7 (README, 'What tuning may look at')",
       true, 0x5DEECE66Dull},
      {"stress", 24, 40, 500, "Stress", "ST_",
       "24 patients that break the stages' assumptions: arms hanging 20-60 deg, the camera "
       "1.1-1.5 m away with hips and thighs in view, references of partial coverage, flat and "
       "male chests, the right side first, a third of 40-60 frames (docs/quality.md); seed 1 is "
       "for tuning, report on others",
       true, 0x2545F4914F6CDD1Dull, true},
  };
  return kPresets;
}

const Preset& find_preset(const std::string& name) {
  for (const auto& p : presets()) {
    if (p.name == name) return p;
  }
  std::string names;
  for (const auto& p : presets()) names += (names.empty() ? "" : ", ") + p.name;
  throw std::invalid_argument("unknown preset '" + name + "' (known: " + names + ")");
}

std::vector<PatientSpec> preset_patients(const Preset& preset, std::uint64_t seed,
                                         std::optional<int> patients) {
  const int n = patients.value_or(preset.patients);
  if (n < 1 || n > 999) throw std::invalid_argument("--patients must be between 1 and 999");
  std::vector<PatientSpec> out;
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::derive(seed ^ preset.seed_salt, static_cast<std::uint64_t>(i), 0);
    PatientSpec s;
    const std::string num = std::to_string(i + 1);
    s.id = preset.id_prefix + std::string(3 - std::min<std::size_t>(3, num.size()), '0') + num;
    s.site = preset.site;
    s.depth_frames = rng.uniform_int(preset.min_frames, preset.max_frames);
    if (preset.stress && rng.chance(1.0 / 3.0)) s.depth_frames = rng.uniform_int(40, 60);
    s.seed = seed;
    s.seed_salt = preset.seed_salt;
    s.index = i;
    s.diverse = preset.diverse;
    s.stress = preset.stress;
    out.push_back(s);
  }
  return out;
}

PatientSummary synthesize_patient(const fs::path& dataset_dir, const PatientSpec& spec,
                                  const SynthOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  auto stream = [&](Stream s, std::uint64_t k = 0) {
    return Rng::derive(spec.seed ^ spec.seed_salt, static_cast<std::uint64_t>(spec.index) + 1, s,
                       k);
  };
  Rng body_rng = stream(kBody), scene_rng = stream(kScene), motion_rng = stream(kMotion),
      timing = stream(kTiming);
  BodyParams body = sample_body_params(body_rng);
  Rng variation_rng = stream(kVariation);
  std::optional<Variation> variation;
  if (spec.diverse) {
    variation = spec.stress ? sample_stress_variation(variation_rng, spec.index)
                            : sample_variation(variation_rng, spec.index);
    apply_body_variation(*variation, variation_rng, body);
    apply_body_family(*variation, variation_rng, body);
  }
  BreathingParams breathing;
  breathing.chest_mm = body_rng.uniform(2.0, 8.0);
  breathing.abdomen_mm = body_rng.uniform(2.0, 8.0);
  const Phantom phantom(body, breathing);
  SceneParams scene = sample_scene(scene_rng, body.height_mm);

  PatientSummary summary;
  summary.id = spec.id;
  summary.body = body.describe();
  const double t0 = timing.uniform(10000.0, 90000.0);
  const auto depth = make_stream(timing, o.streams, t0, t0, spec.depth_frames, 0.0, summary.dropped,
                                 summary.repeated);
  const double color_t0 =
      t0 + timing.uniform(-o.streams.color_offset_max_ms, o.streams.color_offset_max_ms);
  const auto color = make_stream(timing, o.streams, color_t0, t0, 0,
                                 static_cast<double>(depth.back().timestamp_ms) + 20.0,
                                 summary.dropped, summary.repeated);
  MotionParams motion_params = sample_motion(
      motion_rng, (static_cast<double>(depth.back().timestamp_ms) - t0) / 1000.0 + 0.1);
  if (variation) apply_motion_variation(*variation, variation_rng, motion_params);
  const Motion motion(motion_params, 0.52 * body.height_mm);

  const io::Calibration calib = io::kinect_v1_default_calibration();
  const double duration_ms = static_cast<double>(depth.back().timestamp_ms) - t0;
  if (variation) {
    scene.camera_distance_mm = variation->camera_distance_mm;
    scene.camera_pitch_deg = variation->camera_pitch_deg;
    add_side_objects(variation_rng, scene);
    // The bust line at its row: the height is set for the distance, the operator then steps
    // back as far as the turn needs, and the height is set again.
    const Eigen::Vector3d bust(0.0, phantom.y_bust(), 120.0);
    scene.camera_height_mm = camera_height_for_row(scene, calib.depth, bust, variation->bust_row);
    fit_in_frame(scene, phantom, motion, calib.depth, duration_ms, variation->frame_margin_mm);
    scene.camera_height_mm = camera_height_for_row(scene, calib.depth, bust, variation->bust_row);
  } else {
    fit_in_frame(scene, phantom, motion, calib.depth, duration_ms);
  }
  const io::CameraModel depth_cam(calib.depth), color_cam(calib.color);
  const auto depth_rays_table = io::DepthRayTable::shared(depth_cam);
  const auto color_rays_table = io::DepthRayTable::shared(color_cam);
  const io::DepthRayTable &depth_rays = *depth_rays_table, &color_rays = *color_rays_table;
  const Eigen::Matrix4d T_depth_world = T_world_depth_camera(scene).inverse();
  const Eigen::Matrix4d T_color_world = calib.T_color_depth * T_depth_world;
  const Eigen::Vector3d light_color = T_color_world.topLeftCorner<3, 3>() * scene.light_dir_world;
  RenderOutput depth_room, color_room;  // the wall and floor as each camera sees them, once
  depth_room.reset(calib.depth.width, calib.depth.height);
  add_background(scene, T_depth_world, depth_rays, depth_room);
  color_room.reset(calib.color.width, calib.color.height);
  add_background(scene, T_color_world, color_rays, color_room);
  // Render buffers per thread, reused across frames.
  std::vector<RenderOutput> seen_buf(static_cast<std::size_t>(omp_get_max_threads()));
  std::vector<BodyMesh> mesh_buf(seen_buf.size());
  // The body at time t over the room, as the depth camera sees it (exact depth and labels);
  // returns the body's pose in the depth camera.
  auto render_depth_view = [&](double t, RenderOutput& seen, BodyMesh& mesh) {
    phantom.pose(motion.state(t), mesh);
    // The room first, the body over it by the z-test: one copy instead of a clear and a
    // composite pass. The room's label is 0, so the label image is the body's alone.
    seen.reset_to(depth_room);
    const Eigen::Matrix4d T_depth_body = T_depth_world * motion.T_world_body(t);
    rasterize(mesh, T_depth_body, depth_cam, seen, true);
    return T_depth_body;
  };

  const io::PatientPaths paths(dataset_dir / spec.id);
  fs::create_directories(paths.depth_dir);
  fs::create_directories(paths.color_dir);
  fs::create_directories(paths.labels_dir);
  io::PatientInfo info;
  info.id = spec.id;
  info.site = spec.site;
  info.frame_rate_hz = o.streams.rate_hz;
  info.notes =
      "synthetic (torsobench synth, seed " + std::to_string(spec.seed) + "): " + summary.body;
  io::write_patient_info(paths.patient_yaml, info);
  io::write_calibration(paths.calibration_yaml, calib);

  const auto frames_start = std::chrono::steady_clock::now();
  summary.setup_seconds = std::chrono::duration<double>(frames_start - start).count();
  // Depth frames, labels and the truth per frame, in parallel (per-frame random streams keep
  // the output identical whatever the thread count).
  std::vector<io::FrameTruth> truth(depth.size());
  std::vector<std::string> errors(depth.size());
  const auto nd = static_cast<long>(depth.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (long i = 0; i < nd; ++i) {
    const Frame& f = depth[static_cast<std::size_t>(i)];
    try {
      const double t = f.content_time_s;
      RenderOutput& seen = seen_buf[static_cast<std::size_t>(omp_get_thread_num())];
      const Eigen::Matrix4d T_depth_body =
          render_depth_view(t, seen, mesh_buf[static_cast<std::size_t>(omp_get_thread_num())]);
      const cv::Mat labels = to_label_image(seen);
      // A repeated image reuses the noise of the frame it repeats: the same image, byte for byte.
      long source = i;
      while (source > 0 && depth[static_cast<std::size_t>(source)].repeat) --source;
      Rng noise = stream(kDepthNoise, static_cast<std::uint64_t>(source));
      const cv::Mat d = simulate_depth(seen, depth_rays, calib.depth.fx, o.sensor, noise);
      io::write_depth_png(paths.depth_dir / io::frame_file_name(f.id_text, f.timestamp_ms, ".png"),
                          d, o.png_compression);
      io::write_label_png(paths.label(f.id_text), labels);
      io::FrameTruth& row = truth[static_cast<std::size_t>(i)];
      row.frame_id = i;
      row.yaw_deg = motion.yaw_deg(t);
      row.breathing_phase = motion.breathing_phase(t);
      row.T_camera_body = T_depth_body;
    } catch (const std::exception& e) {
      errors[static_cast<std::size_t>(i)] = e.what();
    }
  }
  const auto nc = static_cast<long>(color.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (long i = 0; i < nc; ++i) {
    const Frame& f = color[static_cast<std::size_t>(i)];
    try {
      long source = i;
      while (source > 0 && color[static_cast<std::size_t>(source)].repeat) --source;
      const double t = f.content_time_s;
      BodyMesh& mesh = mesh_buf[static_cast<std::size_t>(omp_get_thread_num())];
      phantom.pose(motion.state(t), mesh);
      RenderOutput& seen = seen_buf[static_cast<std::size_t>(omp_get_thread_num())];
      seen.reset_to(color_room);
      rasterize(mesh, T_color_world * motion.T_world_body(t), color_cam, seen, true);
      Rng noise = stream(kColorNoise, static_cast<std::uint64_t>(source));
      const cv::Mat img = shade_color(seen, light_color, scene.ambient, o.color, noise);
      io::write_color_image(paths.color_dir / io::frame_file_name(f.id_text, f.timestamp_ms,
                                                                  o.jpeg_color ? ".jpg" : ".png"),
                            img, o.jpeg_quality);
    } catch (const std::exception& e) {
#pragma omp critical(tb_synth_errors)
      errors.push_back(e.what());
    }
  }
  for (const auto& e : errors) {
    if (!e.empty()) throw std::runtime_error("synthesising " + spec.id + ": " + e);
  }
  io::write_frame_truth(paths.frames_csv, truth);
  summary.frames_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - frames_start).count();

  // Annotations: pose intervals from the true yaw, an annotator's picks and masks.
  Rng annotator = stream(kAnnotator);
  io::PoseAnnotations poses;
  poses.intervals = {interval_of(truth, -50.0, -20.0), interval_of(truth, -10.0, 10.0),
                     interval_of(truth, 20.0, 50.0)};
  poses.manual = std::array<std::int64_t, 3>{
      pick(truth, poses.intervals[0], annotator.uniform(-40.0, -30.0), annotator),
      pick(truth, poses.intervals[1], 0.0, annotator),
      pick(truth, poses.intervals[2], annotator.uniform(30.0, 40.0), annotator)};
  io::write_pose_annotations(paths.poses_yaml, poses);
  // The annotator's masks: the labels, warped by the annotator's imprecision, kept where the
  // depth frame measured the body (measured_on_body). The tolerance is well above the depth
  // error on the torso at 1 m (sigma ~1.3 mm, steps ~3 mm) and the body's depth change over
  // 2 px at a grazing edge; mixed pixels lie up to metres behind.
  constexpr float kOnBodyMm = 50.0f;
  constexpr int kEdgeWander = 2;
  struct ManualView {
    cv::Mat labels, measured;
  };
  auto view_of = [&](io::View v) {
    const auto& f = depth[static_cast<std::size_t>((*poses.manual)[static_cast<int>(v)])];
    // The frame rendered again as in the frame loop, for its labels and exact depth.
    RenderOutput& seen = seen_buf.front();
    render_depth_view(f.content_time_s, seen, mesh_buf.front());
    const cv::Mat d = io::read_depth_png(paths.depth_dir /
                                         io::frame_file_name(f.id_text, f.timestamp_ms, ".png"));
    return ManualView{to_label_image(seen), measured_on_body(d, seen, kOnBodyMm, kEdgeWander)};
  };
  auto manual_mask = [&](const ManualView& v, bool (*keep)(std::uint8_t)) {
    return cv::Mat(annotate(mask_where(v.labels, keep), annotator, 2.0) & v.measured);
  };
  const ManualView frontal = view_of(io::View::Frontal);
  io::write_mask_png(paths.mask("rPC_F"), manual_mask(frontal, is_rigid_segment));
  io::write_mask_png(paths.mask("wPC_F"), manual_mask(frontal, whole_view));
  io::write_mask_png(paths.mask("rPC_L"), manual_mask(view_of(io::View::Left), is_rigid_segment));
  io::write_mask_png(paths.mask("rPC_R"), manual_mask(view_of(io::View::Right), is_rigid_segment));

  // The "3dMD" reference at the instant of the frontal pick, in a frame of its own.
  Rng ref_rng = stream(kReference);
  const auto& frontal_frame = depth[static_cast<std::size_t>((*poses.manual)[1])];
  const double tf = frontal_frame.content_time_s;
  BodyMesh ref = phantom.reference_surface(motion.breathing_phase(tf), motion.state(tf).twist_deg);
  const Eigen::Matrix4d T_reference_body = random_rigid(ref_rng);
  const double noise_mm = ref_rng.uniform(0.2, 0.5);
  if (variation) crop_reference(*variation, phantom, ref);
  io::Mesh out;
  out.faces = ref.faces;
  out.vertices.reserve(ref.vertices.size());
  const Eigen::Matrix3d Rrb = T_reference_body.topLeftCorner<3, 3>();
  for (std::size_t i = 0; i < ref.vertices.size(); ++i) {
    const Eigen::Vector3d p = ref.vertices[i].cast<double>() +
                              ref_rng.normal(0.0, noise_mm) * ref.normals[i].cast<double>();
    out.vertices.push_back((Rrb * p + T_reference_body.topRightCorner<3, 1>()).cast<float>());
  }
  out.colors = ref.albedo;  // the true albedo per vertex: the colour score's truth
  io::write_ply(paths.reference_ply, out);
  write_hd_photos(paths, phantom, motion, poses, depth, calib, T_color_world, mesh_buf.front(),
                  stream(kHdPhoto));
  write_breast_truth(paths.breasts_yaml, phantom, motion.breathing_phase(tf),
                     motion.state(tf).twist_deg, T_reference_body);
  io::write_transform_txt(paths.T_frontal_reference_txt,
                          truth[static_cast<std::size_t>((*poses.manual)[1])].T_camera_body *
                              T_reference_body.inverse());
  io::write_text_file(
      paths.root / "ground_truth" / "phantom.txt",
      "body: " + summary.body + "\nbreathing: chest " + io::shortest(breathing.chest_mm) +
          " mm, abdomen " + io::shortest(breathing.abdomen_mm) + " mm peak-to-peak at " +
          io::shortest(motion.params().breathing_hz) +
          " Hz\nreference noise: " + io::shortest(noise_mm) +
          " mm RMS along the normals\nwall: " + io::shortest(scene.wall_distance_mm) +
          " mm behind the axis; camera " + io::shortest(scene.camera_distance_mm) +
          " mm from the axis at " + io::shortest(scene.camera_height_mm) + " mm height\n" +
          (variation ? variation->describe() +
                           "clothing: " + (body.clothing.waistband ? "waistband" : "none") +
                           "\nside objects: " + std::to_string(scene.objects.size()) + "\n"
                     : std::string()));

  summary.depth_frames = static_cast<int>(depth.size());
  summary.color_frames = static_cast<int>(color.size());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

std::vector<PatientSummary> synthesize_dataset(const fs::path& dir, const Preset& preset,
                                               std::uint64_t seed, std::optional<int> patients,
                                               const SynthOptions& options) {
  const auto specs = preset_patients(preset, seed, patients);
  io::DatasetInfo info;
  info.name = "synthetic " + preset.name + " (seed " + std::to_string(seed) + ")";
  for (const auto& s : specs) info.patients.push_back(s.id);
  fs::create_directories(dir);
  io::write_dataset_info(dir, info);
  std::vector<PatientSummary> out;
  for (const auto& s : specs) out.push_back(synthesize_patient(dir, s, options));
  return out;
}

}  // namespace tb::gt
