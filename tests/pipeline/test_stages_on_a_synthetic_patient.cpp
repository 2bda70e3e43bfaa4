// Pose selection and segmentation end to end on one synthetic patient with exact ground truth.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "eval/masks.hpp"
#include "eval/transform_error.hpp"
#include "ground_truth/synth.hpp"
#include "pipeline/io/camera_model.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/model/annotate.hpp"
#include "pipeline/model/reconstruct.hpp"
#include "pipeline/model/reference_eval.hpp"
#include "pipeline/pose/patient_poses.hpp"
#include "pipeline/segmentation/segmentation.hpp"
#include "scenarios/scenario.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb {
namespace {

namespace fs = std::filesystem;

struct OnePatient {
  tb::testing::TempDir dir{"torsobench_stages"};
  gt::PatientSpec spec{"P_STAGES", "test", 150, 3, 0};
  OnePatient() {
    io::DatasetInfo info;
    info.name = "test";
    info.patients = {spec.id};
    io::write_dataset_info(dir.path(), info);
    gt::synthesize_patient(dir.path(), spec, gt::SynthOptions{});
  }
};

const OnePatient& patient_data() {
  static const OnePatient p;
  return p;
}

// S1 with the core point-to-plane method: the reconstruction the reference tests measure.
model::Reconstruction reconstruct_s1(const io::Patient& p) {
  const scenarios::Scenario s1 =
      scenarios::load_scenario(scenarios::scenario_file("S1", scenarios::default_scenario_dir()));
  return model::reconstruct(p, s1, *reg::make_method("P2L_TUKEY", reg::MethodConfig{}),
                            model::ReconstructOptions{});
}

TEST(Stages, PoseSelectionFindsTheFrontalPose) {
  const io::Patient p = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  const pose::PatientPoses r =
      pose::select_patient_poses(p, pose::PoseParams{}, pairing::PairingParams{});
  ASSERT_TRUE(r.selection.ok()) << r.selection.message;
  EXPECT_GT(r.pairing.report.paired, 130);
  // The frontal pick lies in the annotated |yaw| <= 10° interval.
  const io::PoseAnnotations a = p.read_pose_annotations();
  EXPECT_TRUE(a.interval(io::View::Frontal).contains(r.frame_ids[1]))
      << "selected " << r.frame_ids[1] << ", interval [" << a.interval(io::View::Frontal).first
      << ", " << a.interval(io::View::Frontal).last << "]";
  // The lateral picks lie on their own sides of the frontal one.
  EXPECT_LT(r.frame_ids[0], r.frame_ids[1]);
  EXPECT_GT(r.frame_ids[2], r.frame_ids[1]);
}

TEST(Stages, FrontalSegmentationAgreesWithTheManualMasks) {
  const io::Patient p = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  const io::PoseAnnotations a = p.read_pose_annotations();
  const cv::Mat frontal = p.read_depth(*p.depth_index((*a.manual)[1]));
  const seg::FrontalSegmentation s =
      seg::segment_frontal(frontal, p.calibration().depth.fy, seg::SegmentationParams{});
  ASSERT_TRUE(s.ok()) << s.message;
  // Thesis table 5.2 averages 0.89 (wPC_F) and 0.77 (rPC_F); on the thesis7 set these stages
  // score 0.87-0.96 and 0.76-0.82 per patient. The bounds leave room for one patient's spread.
  EXPECT_GE(eval::compare_masks(p.read_mask("wPC_F"), s.wpc).jaccard, 0.85);
  EXPECT_GE(eval::compare_masks(p.read_mask("rPC_F"), s.rpc).jaccard, 0.70);
  EXPECT_GT(s.bottom, s.top);
  // BL at the fold: the manual rPC_F ends there. On thesis7 and independent23 BL lies 0-17 rows
  // above it (mean 6); 20 rows leave room for one patient's spread.
  const cv::Mat manual = p.read_mask("rPC_F");
  int fold = -1;
  for (int y = 0; y < manual.rows; ++y) {
    if (cv::countNonZero(manual.row(y)) > 0) fold = y;
  }
  EXPECT_NEAR(s.bottom, fold, 20);
  EXPECT_TRUE(s.message.empty()) << s.message;  // found, not estimated
}

TEST(Stages, ACorruptFrameIsTheLoadersErrorNamingTheFile) {
  tb::testing::TempDir copy{"torsobench_stages_bad"};
  fs::copy(patient_data().dir.path(), copy.path(), fs::copy_options::recursive);
  const io::Patient p = io::Patient::open(copy.path(), "P_STAGES");
  const fs::path victim = p.depth_frames()[40].path;
  fs::resize_file(victim, fs::file_size(victim) / 2);
  try {
    (void)pose::select_patient_poses(io::Patient::open(copy.path(), "P_STAGES"), pose::PoseParams{},
                                     pairing::PairingParams{});
    FAIL() << "a truncated frame must fail";
  } catch (const io::DatasetError& e) {
    EXPECT_EQ(e.file(), victim);
  }
}

TEST(Stages, AnAllZeroDepthFrameFailsTheCellNamingTheFrame) {
  // A pose frame whose sensor lost the scene: the row names the frame's file, not a search over
  // an empty cloud three stages later.
  tb::testing::TempDir copy{"torsobench_stages_zero"};
  fs::copy(patient_data().dir.path(), copy.path(), fs::copy_options::recursive);
  const io::Patient before = io::Patient::open(copy.path(), "P_STAGES");
  const auto manual = *before.read_pose_annotations().manual;
  const fs::path victim =
      before.depth_frames()[*before.depth_index(manual[static_cast<int>(io::View::Frontal)])].path;
  io::write_depth_png(victim, cv::Mat(before.depth_size(), CV_16UC1, cv::Scalar(0)));
  const io::Patient p = io::Patient::open(copy.path(), "P_STAGES");
  const scenarios::Scenario s1 =
      scenarios::load_scenario(scenarios::scenario_file("S1", scenarios::default_scenario_dir()));
  const auto m4 = reg::make_method("M4", reg::MethodConfig{});
  const model::Reconstruction r = model::reconstruct(p, s1, *m4, model::ReconstructOptions{});
  EXPECT_EQ(r.status, "failed");
  EXPECT_NE(r.message.find(victim.string() + ": the frontal view's depth frame holds no depth"),
            std::string::npos)
      << r.message;
}

TEST(Stages, AViewWithoutAColourFrameSaysSoInTheNotes) {
  // No colour frame within the pairing gap of the left pick: GrabCut cannot run there, and the
  // reconstruction says so instead of skipping it silently.
  tb::testing::TempDir copy{"torsobench_stages_nocolor"};
  fs::copy(patient_data().dir.path(), copy.path(), fs::copy_options::recursive);
  const io::Patient before = io::Patient::open(copy.path(), "P_STAGES");
  const auto manual = *before.read_pose_annotations().manual;
  const std::int64_t left = manual[static_cast<int>(io::View::Left)];
  const std::int64_t t_left = before.depth_frames()[*before.depth_index(left)].timestamp_ms;
  for (const auto& c : before.color_frames()) {
    if (std::abs(static_cast<double>(c.timestamp_ms - t_left)) < 300.0) fs::remove(c.path);
  }
  const io::Patient p = io::Patient::open(copy.path(), "P_STAGES");
  scenarios::Scenario s =
      scenarios::load_scenario(scenarios::scenario_file("S1", scenarios::default_scenario_dir()));
  s.rpc.grabcut = true;
  const auto m4 = reg::make_method("M4", reg::MethodConfig{});
  const model::Reconstruction r = model::reconstruct(p, s, *m4, model::ReconstructOptions{});
  EXPECT_EQ(r.status, "ok") << r.message;
  EXPECT_NE(r.notes.find("no colour frame within 70 ms of depth frame " + std::to_string(left) +
                         " (left view): GrabCut skipped, the view uncoloured"),
            std::string::npos)
      << r.notes;
}

TEST(Stages, ReconstructionFromTheManualPicksRecoversTheTorsoMotion) {
  // S1 (manual picks, 30-40° from frontal, and manual masks) with M3: the registration in the
  // regime the thesis designed it for (its 25° pre-rotation is "the average rotation difference
  // between lateral and frontal poses").
  const io::Patient p = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  const scenarios::Scenario s1 =
      scenarios::load_scenario(scenarios::scenario_file("S1", scenarios::default_scenario_dir()));
  const auto m3 = reg::make_method("M3", reg::MethodConfig{});
  const model::Reconstruction r = model::reconstruct(p, s1, *m3, model::ReconstructOptions{});
  ASSERT_EQ(r.status, "ok") << r.message;
  EXPECT_GT(r.model.size(), r.views[1].wpc.size());  // the laterals added points
  // Issue #5 asks for 2° / 10 mm on 6 of 7 patients; a single patient gets the margin of 3° / 15
  // mm.
  for (const auto* lr : {&r.left, &r.right}) {
    ASSERT_TRUE(lr->rotation_error_deg.has_value());
    EXPECT_LT(*lr->rotation_error_deg, 3.0)
        << (lr == &r.left ? "left" : "right") << ": after pre-alignment "
        << *lr->pre_rotation_error_deg << "°, coarse " << *lr->coarse_rotation_error_deg
        << "°, fine " << lr->registration.fine.reason << " after "
        << lr->registration.fine.iterations << " iterations";
    EXPECT_LT(*lr->translation_error_mm, 15.0);
    EXPECT_TRUE(lr->registration.fine.ok());
  }
}

TEST(Stages, TheSharedFrontalEvaluationEqualsTheWholeModelsOne) {
  // The sweep measures wPC_F against the reference once per patient and scenario
  // (model::share_frontal); a model's comparison with that share equals the one over its whole
  // cloud: model-to-reference exactly (the same points, the same queries), reference-to-model to
  // 1e-6 mm (the smaller of two nearest distances, which only a float tie can tell apart).
  const io::Patient p = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  const model::Reconstruction r = reconstruct_s1(p);
  ASSERT_EQ(r.status, "ok") << r.message;
  const std::optional<model::ReferenceScan> ref = model::load_reference(p);
  ASSERT_TRUE(ref.has_value());
  const std::int64_t frame = r.views[1].depth_frame_id;
  const eval::Comparison whole = model::compare_with_reference(*ref, r.model, frame);
  const model::FrontalShare share = model::share_frontal(*ref, r.views[1].wpc, frame);
  const eval::Comparison parts = model::compare_with_reference(*ref, r.model, frame, &share);
  ASSERT_EQ(parts.model_to_reference.distances.size(), whole.model_to_reference.distances.size());
  EXPECT_EQ(parts.model_to_reference.distances, whole.model_to_reference.distances);
  ASSERT_EQ(parts.reference_to_model.distances.size(), whole.reference_to_model.distances.size());
  for (std::size_t v = 0; v < whole.reference_to_model.distances.size(); ++v)
    ASSERT_NEAR(parts.reference_to_model.distances[v], whole.reference_to_model.distances[v], 1e-6)
        << v;
  EXPECT_NEAR(parts.reference_to_model.stats.mean, whole.reference_to_model.stats.mean, 1e-6);
  EXPECT_EQ(parts.model_to_reference.stats.mean, whole.model_to_reference.stats.mean);
  ASSERT_TRUE(parts.model_to_reference_inside && whole.model_to_reference_inside);
  EXPECT_EQ(parts.model_to_reference_inside->mean, whole.model_to_reference_inside->mean);
  EXPECT_EQ(parts.inside_share_pct, whole.inside_share_pct);
  // A share of another frame, or of other points, is not used: the whole model is measured.
  model::FrontalShare other = share;
  other.frame += 1;
  EXPECT_EQ(
      model::compare_with_reference(*ref, r.model, frame, &other).model_to_reference.stats.mean,
      whole.model_to_reference.stats.mean);
  other = share;
  other.points[0].x() += 1.0f;
  other.model_to_reference.assign(other.model_to_reference.size(), 0.0);
  EXPECT_EQ(
      model::compare_with_reference(*ref, r.model, frame, &other).model_to_reference.stats.mean,
      whole.model_to_reference.stats.mean);
}

TEST(Stages, AReferenceWithoutItsTransformIsAlignedToTheFrontalView) {
  // The same patient with ground_truth/T_frontal_reference.txt removed: the reference stays in
  // its own frame (the phantom's, turned and moved away from the camera's) and the frontal view
  // is aligned to it. The alignment lands within 0.2° and 1 mm of the true transform, and the
  // distances within 0.1 mm of those with the transform (issue #20's bound).
  tb::testing::TempDir copy("torsobench_no_transform");
  fs::copy(patient_data().dir.path(), copy.path(), fs::copy_options::recursive);
  const io::Patient given = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  const io::Patient bare = io::Patient::open(copy.path(), "P_STAGES");
  const Eigen::Matrix4d T_frontal_reference =
      io::read_transform_txt(bare.paths().T_frontal_reference_txt);
  fs::remove(bare.paths().T_frontal_reference_txt);

  const model::Reconstruction r = reconstruct_s1(given);
  ASSERT_EQ(r.status, "ok") << r.message;
  const std::int64_t frame = r.views[1].depth_frame_id;
  const std::optional<model::ReferenceScan> ref_given = model::load_reference(given);
  const std::optional<model::ReferenceScan> ref_bare = model::load_reference(bare);
  ASSERT_TRUE(ref_given && ref_bare);
  EXPECT_FALSE(ref_given->aligned());
  ASSERT_TRUE(ref_bare->aligned());
  const model::FrontalShare share_given = model::share_frontal(*ref_given, r.views[1].wpc, frame);
  const model::FrontalShare share_bare = model::share_frontal(*ref_bare, r.views[1].wpc, frame);
  EXPECT_EQ(share_given.alignment, model::kAlignmentGiven);
  EXPECT_EQ(share_bare.alignment, model::kAlignmentIcp);
  const eval::TransformError e =
      eval::transform_error(share_bare.T_reference_model, T_frontal_reference.inverse());
  EXPECT_LT(e.rotation_deg, 0.2);
  EXPECT_LT(e.translation_mm, 1.0);
  const eval::Comparison a =
      model::compare_with_reference(*ref_given, r.model, frame, &share_given);
  const eval::Comparison b = model::compare_with_reference(*ref_bare, r.model, frame, &share_bare);
  EXPECT_NEAR(b.model_to_reference.stats.mean, a.model_to_reference.stats.mean, 0.1);
  EXPECT_NEAR(b.reference_to_model.stats.mean, a.reference_to_model.stats.mean, 0.1);
  EXPECT_NEAR(b.hausdorff_mm, a.hausdorff_mm, 1.0);
  // Without the frontal view's share there is nothing to align to: an error that says so.
  EXPECT_THROW(model::compare_with_reference(*ref_bare, r.model, frame), std::invalid_argument);
}

TEST(Stages, AnotherFrontalFrameIsPlacedByTheChainedTruthRefinedByIcp) {
  // The model is built on a frontal frame 4 frames after the reference's (the manual pick, as
  // S2-S4's automatic one may be): with the transform, the placement starts from the chained true
  // motion and is refined by ICP (given_icp); without it, aligned from scratch (icp). Both land
  // on the same placement: distances within 0.1 mm (issue #20), the transforms within 0.1 deg
  // and 0.5 mm. The refinement stays near the chained truth (what it takes up is breathing and
  // arm motion: under 1 deg and 5 mm).
  tb::testing::TempDir shifted("torsobench_other_frontal"), bare_dir("torsobench_other_bare");
  fs::copy(patient_data().dir.path(), shifted.path(), fs::copy_options::recursive);
  fs::copy(patient_data().dir.path(), bare_dir.path(), fs::copy_options::recursive);
  const io::Patient given = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  io::PoseAnnotations a = given.read_pose_annotations();
  const std::size_t f = *given.depth_index((*a.manual)[1]);
  (*a.manual)[1] = given.depth_frames()[f + 4].id;
  io::write_pose_annotations(shifted.path() / "P_STAGES" / "annotations" / "poses.yaml", a);
  const io::Patient moved = io::Patient::open(shifted.path(), "P_STAGES");
  const io::Patient bare = io::Patient::open(bare_dir.path(), "P_STAGES");
  fs::remove(bare.paths().T_frontal_reference_txt);

  const model::Reconstruction r = reconstruct_s1(moved);
  ASSERT_EQ(r.status, "ok") << r.message;
  const std::int64_t frame = r.views[1].depth_frame_id;
  const std::optional<model::ReferenceScan> ref_given = model::load_reference(given);
  const std::optional<model::ReferenceScan> ref_bare = model::load_reference(bare);
  ASSERT_TRUE(ref_given && ref_bare);
  ASSERT_NE(frame, ref_given->frame_id);
  const model::FrontalShare g = model::share_frontal(*ref_given, r.views[1].wpc, frame);
  const model::FrontalShare b = model::share_frontal(*ref_bare, r.views[1].wpc, frame);
  EXPECT_EQ(g.alignment, model::kAlignmentGivenIcp);
  EXPECT_EQ(b.alignment, model::kAlignmentIcp);
  // The chained truth T_cam_body(reference) T_cam_body(model)^-1, from frames.csv.
  const auto body = [&](std::int64_t id) {
    for (const auto& t : ref_given->truth)
      if (t.frame_id == id) return t.T_camera_body;
    ADD_FAILURE() << "no frames.csv row for frame " << id;
    return Eigen::Matrix4d(Eigen::Matrix4d::Identity());
  };
  const Eigen::Matrix4d chained_T = body(ref_given->frame_id) * body(frame).inverse();
  const eval::TransformError refined = eval::transform_error(g.T_reference_model, chained_T);
  EXPECT_LT(refined.rotation_deg, 1.0);
  EXPECT_LT(refined.translation_mm, 5.0);
  // The bare reference stays in its own frame: its placement is the given one's composed with
  // the inverse of T_frontal_reference, up to the points each refinement keeps over the
  // reference at its own start (1 mm: a fifth of the sensor's noise at 1 m).
  const Eigen::Matrix4d T_frontal_reference =
      io::read_transform_txt(given.paths().T_frontal_reference_txt);
  const eval::TransformError e = eval::transform_error(
      b.T_reference_model, T_frontal_reference.inverse() * g.T_reference_model);
  EXPECT_LT(e.rotation_deg, 0.1);
  EXPECT_LT(e.translation_mm, 1.0);
  const eval::Comparison cg = model::compare_with_reference(*ref_given, r.model, frame, &g);
  const eval::Comparison cb = model::compare_with_reference(*ref_bare, r.model, frame, &b);
  EXPECT_NEAR(cb.model_to_reference.stats.mean, cg.model_to_reference.stats.mean, 0.1);
  EXPECT_NEAR(cb.reference_to_model.stats.mean, cg.reference_to_model.stats.mean, 0.1);
  // Without the share, the given reference is placed by the chained truth alone: the refined
  // placement fits no worse.
  const eval::Comparison chained = model::compare_with_reference(*ref_given, r.model, frame);
  EXPECT_LE(cg.model_to_reference.stats.mean, chained.model_to_reference.stats.mean + 0.01);
  EXPECT_GT(g.alignment_median_mm, 0.0);
}

// The patient with its reference rewritten by `edit` (vertices in the manual frontal camera's
// frame; faces with a dropped vertex go) and the model built on a frontal frame 4 frames after
// the reference's, as S2-S4's automatic pick may be: its placement is refined (given_icp).
struct EditedReference {
  tb::testing::TempDir dir{"torsobench_edited_reference"};
  model::Reconstruction r;
  std::optional<model::ReferenceScan> ref;
  explicit EditedReference(
      const std::function<bool(Eigen::Vector3f&, const Eigen::Vector3f& centre)>& edit) {
    fs::copy(patient_data().dir.path(), dir.path(), fs::copy_options::recursive);
    const io::Patient p = io::Patient::open(dir.path(), "P_STAGES");
    const io::PoseAnnotations original = p.read_pose_annotations();
    io::PoseAnnotations a = original;
    (*a.manual)[1] = p.depth_frames()[*p.depth_index((*a.manual)[1]) + 4].id;
    const fs::path poses = dir.path() / "P_STAGES" / "annotations" / "poses.yaml";
    io::write_pose_annotations(poses, a);
    const Eigen::Matrix4d T = io::read_transform_txt(p.paths().T_frontal_reference_txt);
    io::Mesh m = io::read_ply(p.paths().reference_ply);
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();
    for (auto& v : m.vertices) {
      v = (T * v.cast<double>().homogeneous()).head<3>().cast<float>();
      centre += v / static_cast<float>(m.vertices.size());
    }
    std::vector<int> index(m.vertices.size(), -1);
    io::Mesh out;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      Eigen::Vector3f v = m.vertices[i];
      if (!edit(v, centre)) continue;
      index[i] = static_cast<int>(out.vertices.size());
      out.vertices.push_back(
          (T.inverse() * v.cast<double>().homogeneous()).head<3>().cast<float>());
    }
    for (const auto& f : m.faces) {
      const Eigen::Vector3i g(index[static_cast<std::size_t>(f[0])],
                              index[static_cast<std::size_t>(f[1])],
                              index[static_cast<std::size_t>(f[2])]);
      if (g.minCoeff() >= 0) out.faces.push_back(g);
    }
    io::write_ply(p.paths().reference_ply, out);
    r = reconstruct_s1(io::Patient::open(dir.path(), "P_STAGES"));
    // The reference belongs to the original manual pick.
    io::write_pose_annotations(poses, original);
    ref = model::load_reference(io::Patient::open(dir.path(), "P_STAGES"));
  }
};

TEST(Stages, AReferenceCoveringHalfTheViewIsPlacedOnThatHalf) {
  // Only the half of the reference at +x of the frontal camera: the refinement uses the frontal
  // points over it (about half of them) and lands as near the chained truth as a whole one does
  // (within 1 deg and 5 mm), with a median residual inside the 3 mm bound.
  const EditedReference half(
      [](Eigen::Vector3f& v, const Eigen::Vector3f& c) { return v.x() >= c.x(); });
  ASSERT_EQ(half.r.status, "ok") << half.r.message;
  ASSERT_TRUE(half.ref);
  const model::FrontalShare s =
      model::share_frontal(*half.ref, half.r.views[1].wpc, half.r.views[1].depth_frame_id);
  EXPECT_EQ(s.alignment, model::kAlignmentGivenIcp) << s.failure;
  EXPECT_GT(s.over_reference_pct, 25.0);
  EXPECT_LT(s.over_reference_pct, 65.0);
  EXPECT_LE(s.alignment_median_mm, model::kPlacementMaxMedianMm);
  const auto body = [&](std::int64_t id) {
    for (const auto& t : half.ref->truth)
      if (t.frame_id == id) return t.T_camera_body;
    ADD_FAILURE() << "no frames.csv row for frame " << id;
    return Eigen::Matrix4d(Eigen::Matrix4d::Identity());
  };
  const Eigen::Matrix4d chained_T =
      body(half.ref->frame_id) * body(half.r.views[1].depth_frame_id).inverse();
  const eval::TransformError e = eval::transform_error(s.T_reference_model, chained_T);
  EXPECT_LT(e.rotation_deg, 1.0);
  EXPECT_LT(e.translation_mm, 5.0);
  EXPECT_NO_THROW(
      model::compare_with_reference(*half.ref, half.r.model, half.r.views[1].depth_frame_id, &s));
}

TEST(Stages, AReferenceThatDoesNotFitFailsItsPlacementWithTheReason) {
  // The reference scaled by 1.12 about its centre: no rigid placement brings the view within
  // 3 mm of it. The share says failed and why; the distances refuse to be measured.
  const EditedReference scaled([](Eigen::Vector3f& v, const Eigen::Vector3f& c) {
    v = c + 1.12f * (v - c);
    return true;
  });
  ASSERT_EQ(scaled.r.status, "ok") << scaled.r.message;
  const model::FrontalShare s =
      model::share_frontal(*scaled.ref, scaled.r.views[1].wpc, scaled.r.views[1].depth_frame_id);
  EXPECT_TRUE(s.failed());
  EXPECT_GT(s.alignment_median_mm, model::kPlacementMaxMedianMm);
  EXPECT_NE(s.failure.find("reference placement (given_icp) failed: the frontal view's median"),
            std::string::npos)
      << s.failure;
  EXPECT_THROW(model::compare_with_reference(*scaled.ref, scaled.r.model,
                                             scaled.r.views[1].depth_frame_id, &s),
               std::invalid_argument);
  // A reference beside the view (moved 0.5 m): nothing of the view lies over it.
  const EditedReference away([](Eigen::Vector3f& v, const Eigen::Vector3f&) {
    v.x() += 500.0f;
    return true;
  });
  const model::FrontalShare a =
      model::share_frontal(*away.ref, away.r.views[1].wpc, away.r.views[1].depth_frame_id);
  EXPECT_TRUE(a.failed());
  EXPECT_NE(a.failure.find("lies over the reference"), std::string::npos) << a.failure;
}

TEST(Stages, LandmarksStartTheAlignmentOfAReferenceWithoutItsTransform) {
  // Four pixels on the torso of the manual frontal frame, and the points they show in the
  // reference's own frame (through the true transform): as landmarks.yaml, they start the ICP
  // (landmarks_icp), which lands within 0.2 deg and 1 mm of the truth, as from principal axes.
  tb::testing::TempDir copy("torsobench_landmarks");
  fs::copy(patient_data().dir.path(), copy.path(), fs::copy_options::recursive);
  const io::Patient bare = io::Patient::open(copy.path(), "P_STAGES");
  const Eigen::Matrix4d T_frontal_reference =
      io::read_transform_txt(bare.paths().T_frontal_reference_txt);
  fs::remove(bare.paths().T_frontal_reference_txt);
  const std::int64_t frontal = (*bare.read_pose_annotations().manual)[1];
  const cv::Mat depth = bare.read_depth(*bare.depth_index(frontal));
  const cv::Mat mask = bare.read_mask("rPC_F");
  const cv::Rect box = cv::boundingRect(mask);
  const io::CameraModel camera(bare.calibration().depth);
  const Eigen::Matrix4d T_reference_frontal = T_frontal_reference.inverse();
  std::string yaml = "reference:\n", pixels = "frontal:\n";
  const std::array<std::array<double, 2>, 4> at = {
      {{0.5, 0.5}, {0.2, 0.45}, {0.8, 0.45}, {0.5, 0.85}}};
  for (std::size_t i = 0; i < at.size(); ++i) {
    const int u = box.x + static_cast<int>(at[i][0] * box.width);
    const int v = box.y + static_cast<int>(at[i][1] * box.height);
    ASSERT_TRUE(mask.at<std::uint8_t>(v, u) && depth.at<std::uint16_t>(v, u)) << u << " " << v;
    const Eigen::Vector3d p =
        (T_reference_frontal *
         camera.back_project(u, v, depth.at<std::uint16_t>(v, u)).homogeneous())
            .head<3>();
    yaml += fmt::format("  p{}: [{:.3f}, {:.3f}, {:.3f}]\n", i, p.x(), p.y(), p.z());
    pixels += fmt::format("  p{}: [{}, {}]\n", i, u, v);
  }
  const fs::path file = bare.paths().landmarks_yaml;
  io::write_text_file(file, yaml + pixels);
  const std::optional<model::ReferenceScan> ref = model::load_reference(bare);
  ASSERT_TRUE(ref && ref->landmarks);
  EXPECT_EQ(ref->landmarks->frame, frontal);
  EXPECT_LT(ref->landmarks->rms_mm, 3.0);  // the 5x5 median depth against the pixel's own

  const model::Reconstruction r = reconstruct_s1(bare);
  ASSERT_EQ(r.status, "ok") << r.message;
  const model::FrontalShare share =
      model::share_frontal(*ref, r.views[1].wpc, r.views[1].depth_frame_id);
  EXPECT_EQ(share.alignment, model::kAlignmentLandmarksIcp);
  const eval::TransformError e =
      eval::transform_error(share.T_reference_model, T_reference_frontal);
  EXPECT_LT(e.rotation_deg, 0.2);
  EXPECT_LT(e.translation_mm, 1.0);

  // Bad landmarks are the file's error: too few, on one line, a pixel off the frame.
  const auto error_of = [&](const std::string& text) {
    io::write_text_file(file, text);
    try {
      model::load_reference(bare);
    } catch (const io::DatasetError& x) {
      return std::string(x.what());
    }
    return std::string("no error");
  };
  std::string m =
      error_of("reference: {a: [0, 0, 0], b: [100, 0, 0]}\nfrontal: {a: [1, 1], b: [2, 2]}\n");
  EXPECT_NE(m.find("landmarks.yaml: names 2 landmark(s) in both"), std::string::npos) << m;
  m = error_of(
      "reference: {a: [0, 0, 0], b: [100, 0, 0], c: [200, 1, 0]}\n"
      "frontal: {a: [1, 1], b: [2, 2], c: [3, 3]}\n");
  EXPECT_NE(m.find("on one line"), std::string::npos) << m;
  m = error_of(
      "reference: {a: [0, 0, 0], b: [100, 0, 0], c: [0, 100, 0]}\n"
      "frontal: {a: [5000, 1], b: [2, 2], c: [3, 3]}\n");
  EXPECT_NE(m.find("frontal.a: pixel outside the 640 x 480 depth frame"), std::string::npos) << m;
}

TEST(Stages, AnnotateStartsFromTheAutomaticPicksAndMasks) {
  // The patient without its annotations: annotate picks the three poses automatically (inside
  // the true intervals) and writes the automatic masks of those frames; given the annotator's
  // picks instead, the masks are exactly `segment`'s automatic ones on them.
  tb::testing::TempDir copy("torsobench_annotate");
  fs::copy(patient_data().dir.path(), copy.path(), fs::copy_options::recursive);
  const io::Patient original = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  const io::PoseAnnotations truth = original.read_pose_annotations();
  fs::remove_all(copy.path() / "P_STAGES" / "annotations");
  const io::Patient bare = io::Patient::open(copy.path(), "P_STAGES");
  const model::AnnotateResult r =
      model::annotate_patient(bare, model::ReconstructOptions{}, model::AnnotateOptions{});
  EXPECT_TRUE(r.automatic_picks);
  for (const io::View v : io::kViews)
    EXPECT_TRUE(truth.interval(v).contains(r.picks[static_cast<int>(v)])) << io::view_key(v);
  ASSERT_EQ(r.segmentation.status, "ok") << r.segmentation.message;
  const io::Patient annotated = io::Patient::open(copy.path(), "P_STAGES");
  ASSERT_TRUE(annotated.has_pose_annotations());
  EXPECT_EQ(*annotated.read_pose_annotations().manual, r.picks);
  for (const char* name : model::kEvaluatedSegments) {
    ASSERT_TRUE(annotated.has_mask(name)) << name;
    // Against the annotator's masks (on the annotator's frames, a few frames away): as `segment`
    // scores the automatic masks, at least 0.6 (README: 0.76-0.93 on the synthetic sets).
    EXPECT_GT(eval::compare_masks(original.read_mask(name), annotated.read_mask(name)).jaccard, 0.6)
        << name;
  }
  // Existing annotations are not replaced without overwrite.
  EXPECT_THROW(
      model::annotate_patient(annotated, model::ReconstructOptions{}, model::AnnotateOptions{}),
      io::DatasetError);
  model::AnnotateOptions given;
  given.picks = *truth.manual;
  given.overwrite = true;
  given.interval_half_width = 3;
  model::annotate_patient(annotated, model::ReconstructOptions{}, given);
  const model::SegmentationEvaluation s =
      model::evaluate_segmentation(original, model::ReconstructOptions{}.segmentation);
  const io::Patient again = io::Patient::open(copy.path(), "P_STAGES");
  EXPECT_EQ(again.read_pose_annotations().interval(io::View::Frontal).first,
            (*truth.manual)[1] - 3);
  for (std::size_t k = 0; k < model::kEvaluatedSegments.size(); ++k) {
    const cv::Mat m = again.read_mask(model::kEvaluatedSegments[k]);
    EXPECT_EQ(cv::countNonZero(m != s.automatic[k]), 0) << model::kEvaluatedSegments[k];
  }
  // A pick that is no frame of the patient is an error naming the depth folder.
  given.picks = std::array<std::int64_t, 3>{1, 999999, 3};
  EXPECT_THROW(model::annotate_patient(again, model::ReconstructOptions{}, given),
               io::DatasetError);
}

TEST(Stages, ASharedCoarseStartGivesEachMethodTheRegistrationOfItsOwnStart) {
  // The sweep and `reconstruct` compute the pre-alignments and the coarse stage once for all the
  // methods of a patient x scenario: a method's registration from that start is the one it makes
  // from its own (the same deterministic stage on the same clouds), to the bit.
  const io::Patient p = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  const scenarios::Scenario s1 =
      scenarios::load_scenario(scenarios::scenario_file("S1", scenarios::default_scenario_dir()));
  const model::ReconstructOptions o;
  const model::Reconstruction views = model::prepare_views(p, s1, o);
  ASSERT_EQ(views.status, "ok") << views.message;
  const model::RegistrationStart start = model::start_registration(views, o);
  EXPECT_GT(start.time_ms, 0.0);
  for (const char* name : {"M3", "P2L_TUKEY"}) {
    const auto method = reg::make_method(name, reg::MethodConfig{});
    const model::Reconstruction own = model::register_and_merge(p, views, *method, o);
    const model::Reconstruction shared = model::register_and_merge(p, views, *method, o, &start);
    ASSERT_EQ(shared.status, "ok") << shared.message;
    for (const auto side : {&model::Reconstruction::left, &model::Reconstruction::right}) {
      const reg::ViewRegistration& a = (own.*side).registration;
      const reg::ViewRegistration& b = (shared.*side).registration;
      EXPECT_EQ(a.T_pre, b.T_pre) << name;
      EXPECT_EQ(a.coarse.T_target_source, b.coarse.T_target_source) << name;
      EXPECT_EQ(a.T_frontal_lateral, b.T_frontal_lateral) << name;
      EXPECT_EQ(a.fine.iterations, b.fine.iterations) << name;
      // The start's time is in each cell's: it is part of registering the view.
      EXPECT_GE(b.time_ms, b.fine.time_ms) << name;
    }
    EXPECT_EQ(own.model.points, shared.model.points) << name;
    EXPECT_GE(shared.time_registration_ms, start.time_ms) << name;
  }
}

TEST(Stages, AutomaticReconstructionRunsEveryStageAndReportsItsErrors) {
  // S2 end to end. Its accuracy is not asserted here: on these data the automatic lateral picks
  // lie 45-65° from frontal and the thesis's fixed 25° pre-rotation can leave the fine stage too
  // far off (issue #5's note gives the per-patient numbers).
  const io::Patient p = io::Patient::open(patient_data().dir.path(), "P_STAGES");
  const scenarios::Scenario s2 =
      scenarios::load_scenario(scenarios::scenario_file("S2", scenarios::default_scenario_dir()));
  const auto m3 = reg::make_method("M3", reg::MethodConfig{});
  const model::Reconstruction r = model::reconstruct(p, s2, *m3, model::ReconstructOptions{});
  ASSERT_EQ(r.status, "ok") << r.message;
  for (const auto* lr : {&r.left, &r.right}) {
    ASSERT_TRUE(lr->rotation_error_deg.has_value());
    EXPECT_TRUE(std::isfinite(*lr->rotation_error_deg));
    EXPECT_FALSE(lr->registration.fine.reason.empty());
    EXPECT_GT(lr->registration.keypoints_source, 10u);
  }
  // Manual segmentation with automatic poses is refused with a message, not a crash.
  scenarios::Scenario odd = s2;
  odd.segmentation = scenarios::Source::Manual;
  const model::Reconstruction bad = model::reconstruct(p, odd, *m3, model::ReconstructOptions{});
  EXPECT_EQ(bad.status, "failed");
  EXPECT_NE(bad.message.find("manual segmentation"), std::string::npos);
}

}  // namespace
}  // namespace tb
