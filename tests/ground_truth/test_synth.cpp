// Synthetic patients: valid datasets with exact, consistent ground truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>

#include "eval/distances.hpp"
#include "ground_truth/phantom.hpp"
#include "ground_truth/synth.hpp"
#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/inspect.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::gt {
namespace {

namespace fs = std::filesystem;

// Two small patients (60 frames: a quick turn), one with the full sensor model, one noise-free,
// generated once for the whole suite.
struct Generated {
  tb::testing::TempDir dir{"torsobench_synth"};
  PatientSpec noisy{"S_NOISY", "test", 60, 5, 0};
  PatientSpec clean{"S_CLEAN", "test", 60, 5, 1};
  Generated() {
    io::DatasetInfo info;
    info.name = "test";
    info.patients = {noisy.id, clean.id};
    io::write_dataset_info(dir.path(), info);
    synthesize_patient(dir.path(), noisy, SynthOptions{});
    SynthOptions quiet;
    quiet.sensor = SensorParams::noise_free();
    quiet.color.noise = quiet.color.blur = false;
    synthesize_patient(dir.path(), clean, quiet);
  }
};

const Generated& generated() {
  static const Generated g;
  return g;
}

TEST(Synth, WritesValidPatients) {
  const auto r = io::inspect_dataset(generated().dir.path());
  ASSERT_TRUE(r.problems.empty());
  for (const auto& p : r.patients) {
    for (const auto& problem : p.problems) ADD_FAILURE() << problem.to_string();
    EXPECT_EQ(p.depth.frames, 60u);
    EXPECT_GT(p.color.frames, 50u);
    EXPECT_TRUE(p.has_poses && p.has_manual_picks && p.has_frames_csv && p.has_T_frontal_reference);
    EXPECT_EQ(p.masks.size(), 4u);
    EXPECT_GE(p.reference_triangles, 200000u);
    EXPECT_EQ(p.label_images, 60u);
    EXPECT_NEAR(p.depth.mean_rate_hz(), 15.0, 1.0);
  }
}

TEST(Synth, PoseIntervalsFollowTheTrueYawAndPicksLieInside) {
  const io::Patient p = io::Patient::open(generated().dir.path(), "S_NOISY");
  const auto truth = io::read_frame_truth(p.paths().frames_csv);
  const auto poses = p.read_pose_annotations();
  auto yaw = [&](std::int64_t id) { return truth.at(static_cast<std::size_t>(id)).yaw_deg; };
  const double lo[3] = {-50, -10, 20}, hi[3] = {-20, 10, 50};
  for (const io::View v : io::kViews) {
    const auto& iv = poses.interval(v);
    const int i = static_cast<int>(v);
    EXPECT_GE(yaw(iv.first), lo[i]);
    EXPECT_LE(yaw(iv.last), hi[i]);
    ASSERT_TRUE(poses.manual);
    EXPECT_TRUE(iv.contains((*poses.manual)[static_cast<std::size_t>(i)]));
  }
  // The turn goes from the left view to the right one, monotonically.
  for (std::size_t k = 1; k < truth.size(); ++k)
    EXPECT_GE(truth[k].yaw_deg, truth[k - 1].yaw_deg - 1e-9);
  EXPECT_LT(truth.front().yaw_deg, -80.0);
  EXPECT_GT(truth.back().yaw_deg, 80.0);
}

TEST(Synth, LabelsAgreeWithTheRenderedDepth) {
  // On the noise-free patient every labelled body pixel with depth lies in front of the wall,
  // and every unlabelled pixel with depth is the room behind.
  const io::Patient p = io::Patient::open(generated().dir.path(), "S_CLEAN");
  std::size_t agree = 0, total = 0;
  for (std::size_t i = 0; i < p.depth_frames().size(); i += 7) {
    const cv::Mat d = p.read_depth(i);
    const cv::Mat l =
        io::read_label_png(p.paths().label(p.depth_frames()[i].id_text), p.depth_size());
    for (int v = 0; v < d.rows; ++v) {
      for (int u = 0; u < d.cols; ++u) {
        const auto z = d.at<std::uint16_t>(v, u);
        if (z == 0) continue;
        const bool body = l.at<std::uint8_t>(v, u) != 0;
        agree += body == (z < 1500);  // the body is within 1.5 m, the wall beyond 2.6 m
        ++total;
      }
    }
  }
  EXPECT_EQ(agree, total);
}

TEST(Synth, TFrontalReferenceMapsTheReferenceOntoTheNoiseFreeFrontalRender) {
  const io::Patient p = io::Patient::open(generated().dir.path(), "S_CLEAN");
  const auto poses = p.read_pose_annotations();
  const std::size_t frontal = static_cast<std::size_t>((*poses.manual)[1]);
  const cv::Mat d = p.read_depth(frontal);
  const cv::Mat l =
      io::read_label_png(p.paths().label(p.depth_frames()[frontal].id_text), p.depth_size());
  const io::CameraModel cam(p.calibration().depth);
  std::vector<Eigen::Vector3f> points;
  for (int v = 0; v < d.rows; v += 2) {
    for (int u = 0; u < d.cols; u += 2) {
      if (d.at<std::uint16_t>(v, u) == 0 || !is_rigid_segment(l.at<std::uint8_t>(v, u))) continue;
      points.push_back(cam.back_project(u, v, d.at<std::uint16_t>(v, u)).cast<float>());
    }
  }
  ASSERT_GT(points.size(), 5000u);
  io::Mesh ref = io::read_ply(p.paths().reference_ply);
  const Eigen::Matrix4d T = io::read_transform_txt(p.paths().T_frontal_reference_txt);
  for (auto& v : ref.vertices) v = (T * v.cast<double>().homogeneous()).head<3>().cast<float>();
  const auto dist =
      eval::one_sided_distances(points, {ref.vertices, ref.faces}, {}, "render_to_reference");
  // Depth rounded to 1 mm (0.29 mm RMS) and the scan's 0.2–0.5 mm noise: well under 1 mm RMS.
  RecordProperty("rms_mm", std::to_string(dist.stats.rms));
  EXPECT_LT(dist.stats.rms, 1.0);
  EXPECT_LT(dist.stats.median, 0.6);
}

// 255 where a label image shows the rigid torso segment (the true rPC region), else 0.
cv::Mat rigid_pixels(const cv::Mat& labels) {
  cv::Mat out(labels.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < labels.rows; ++v) {
    for (int u = 0; u < labels.cols; ++u)
      out.at<std::uint8_t>(v, u) = is_rigid_segment(labels.at<std::uint8_t>(v, u)) ? 255 : 0;
  }
  return out;
}

TEST(Synth, ManualMasksCoverTheirBodyPartsUpToAnnotatorNoise) {
  const io::Patient p = io::Patient::open(generated().dir.path(), "S_CLEAN");
  const auto poses = p.read_pose_annotations();
  const std::size_t frontal = static_cast<std::size_t>((*poses.manual)[1]);
  const cv::Mat l =
      io::read_label_png(p.paths().label(p.depth_frames()[frontal].id_text), p.depth_size());
  const cv::Mat truth = rigid_pixels(l);
  const cv::Mat manual = p.read_mask("rPC_F");
  const double inter = cv::countNonZero(truth & manual), uni = cv::countNonZero(truth | manual);
  // ±2 px of boundary noise on a ~300 x 250 px region: Jaccard about 0.97; never exact.
  EXPECT_GT(inter / uni, 0.9);
  EXPECT_LT(inter / uni, 1.0);
}

// The thesis's manual masks come from the view's point cloud (§5.2): a mask pixel is a point the
// sensor measured on the body. With the full sensor model the depth has holes and shadow bands
// on the body, and edge pixels that see the wall: the masks must skip them and still cover the
// rest of their body parts. (The generator puts the wall at least 2.7 m from the camera and the
// patient within about 1.3 m of it, so 2 m tells the body from the wall.)
TEST(Synth, ManualMasksHoldOnlyPointsTheSensorMeasuredOnTheBody) {
  const io::Patient p = io::Patient::open(generated().dir.path(), "S_NOISY");
  const auto poses = p.read_pose_annotations();
  const std::array<std::pair<const char*, int>, 4> masks{
      {{"rPC_L", 0}, {"rPC_F", 1}, {"rPC_R", 2}, {"wPC_F", 1}}};
  long unmeasured_rigid = 0;
  for (const auto& [name, view] : masks) {
    const auto index = p.depth_index((*poses.manual)[static_cast<std::size_t>(view)]);
    ASSERT_TRUE(index) << name;
    const cv::Mat d = p.read_depth(*index);
    const cv::Mat l =
        io::read_label_png(p.paths().label(p.depth_frames()[*index].id_text), p.depth_size());
    const cv::Mat manual = p.read_mask(name);
    const cv::Mat on_body = (d > 0) & (d < 2000);
    EXPECT_EQ(cv::countNonZero(manual & ~on_body), 0)
        << name << " has pixels with no point measured on the body";
    if (std::string(name) == "wPC_F") continue;
    const cv::Mat rigid = rigid_pixels(l);
    unmeasured_rigid += cv::countNonZero(rigid & ~on_body);
    // Against the rigid pixels measured on the body, only the ±2 px annotator noise remains.
    const cv::Mat truth = rigid & on_body;
    const double inter = cv::countNonZero(truth & manual), uni = cv::countNonZero(truth | manual);
    EXPECT_GT(inter / uni, 0.9) << name;
  }
  // The test means something only if the sensor left the rigid torso unmeasured somewhere.
  EXPECT_GT(unmeasured_rigid, 100);
}

std::vector<std::pair<std::string, std::string>> read_tree(const fs::path& root) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    files.emplace_back(fs::relative(e.path(), root).string(),
                       std::string(std::istreambuf_iterator<char>(in), {}));
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Synth, SameSeedGivesIdenticalFilesAndAnotherSeedOtherPatients) {
  tb::testing::TempDir a("torsobench_seed_a"), b("torsobench_seed_b"), c("torsobench_seed_c");
  const PatientSpec spec{"S", "test", 30, 9, 0};
  synthesize_patient(a.path(), spec, SynthOptions{});
  synthesize_patient(b.path(), spec, SynthOptions{});
  PatientSpec other = spec;
  other.seed = 10;
  synthesize_patient(c.path(), other, SynthOptions{});
  const auto ta = read_tree(a.path()), tb_ = read_tree(b.path()), tc = read_tree(c.path());
  ASSERT_EQ(ta.size(), tb_.size());
  for (std::size_t i = 0; i < ta.size(); ++i) {
    EXPECT_EQ(ta[i].first, tb_[i].first);
    EXPECT_TRUE(ta[i].second == tb_[i].second) << ta[i].first << " differs between two runs";
  }
  EXPECT_NE(read_tree(a.path() / "S" / "ground_truth"), read_tree(c.path() / "S" / "ground_truth"));
}

TEST(Synth, PresetsAreKnownAndSized) {
  EXPECT_EQ(find_preset("thesis7").patients, 7);
  EXPECT_EQ(find_preset("independent23").patients, 23);
  EXPECT_THROW(find_preset("nope"), std::invalid_argument);
  for (const auto& s : preset_patients(find_preset("thesis7"), 1)) {
    EXPECT_GE(s.depth_frames, 330);
    EXPECT_LE(s.depth_frames, 630);
  }
}

}  // namespace
}  // namespace tb::gt
