#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "apps/patient_loop.hpp"
#include "commands.hpp"
#include "eval/masks.hpp"
#include "eval/summary.hpp"
#include "options.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/model/annotate.hpp"
#include "pipeline/model/segmentation_eval.hpp"
#include "pipeline/model/stage_options.hpp"
#include "pipeline/pose/patient_poses.hpp"
#include "reports/annotation_page.hpp"
#include "reports/csv.hpp"

namespace tb::app {
namespace {

namespace fs = std::filesystem;

struct SegmentArgs {
  std::string dataset, out;
  std::vector<std::string> patients;
  bool debug_images = false;
  seg::SegmentationParams params;
  std::string stages;  // a YAML file with `stages:`
};

const auto& kSegments = model::kEvaluatedSegments;

struct PatientRow {
  std::string id, site, status = "ok", message;
  int top = -1, bottom = -1;
  std::array<std::optional<eval::MaskScores>, 4> scores;  // kSegments order
  double seconds = 0.0;
};

// The depth map (grey, nearer is brighter), the automatic mask (green), the manual mask's outline
// (red), TL (blue line) and BL (orange line), and the torso edges found (magenta, seeds as dots).
cv::Mat overlay(const cv::Mat& depth, const cv::Mat& automatic, const cv::Mat& manual, int top,
                int bottom, const std::vector<const seg::TorsoEdge*>& edges) {
  cv::Mat gray(depth.size(), CV_8UC1, cv::Scalar(0));
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi, nullptr, nullptr, depth > 0);
  if (hi > lo) depth.convertTo(gray, CV_8U, -200.0 / (hi - lo), 230.0 + 200.0 * lo / (hi - lo));
  gray.setTo(0, depth == 0);
  cv::Mat img;
  cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
  if (!automatic.empty()) {
    cv::Mat tint(img.size(), CV_8UC3, cv::Scalar(0, 160, 0));
    cv::Mat blended;
    cv::addWeighted(img, 0.55, tint, 0.45, 0.0, blended);
    blended.copyTo(img, automatic);
  }
  if (!manual.empty()) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(manual.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(img, contours, -1, cv::Scalar(0, 0, 255), 1);
  }
  for (const seg::TorsoEdge* e : edges) {
    if (!e || e->region.empty()) continue;
    img.setTo(cv::Scalar(255, 0, 255), e->region);
    if (e->seed.x >= 0) cv::circle(img, e->seed, 4, cv::Scalar(255, 255, 0), -1);
  }
  if (top >= 0) cv::line(img, {0, top}, {img.cols - 1, top}, cv::Scalar(255, 160, 0), 1);
  if (bottom >= 0) cv::line(img, {0, bottom}, {img.cols - 1, bottom}, cv::Scalar(0, 200, 255), 1);
  return img;
}

// Each segment's overlay (over its picked frame) as dir/<prefix><segment>.png.
void write_overlays(const model::SegmentationEvaluation& e, const io::Patient& patient,
                    const fs::path& dir, const std::string& prefix) {
  const seg::FrontalSegmentation& f = e.frontal;
  const std::array<std::vector<const seg::TorsoEdge*>, 4> edges = {{{&f.left_edge, &f.right_edge},
                                                                    {&f.left_edge, &f.right_edge},
                                                                    {&e.lateral[0].edge},
                                                                    {&e.lateral[1].edge}}};
  const std::array<io::View, 4> views = {io::View::Frontal, io::View::Frontal, io::View::Right,
                                         io::View::Left};
  for (std::size_t k = 0; k < views.size(); ++k) {
    const char* name = kSegments[k];
    const cv::Mat manual = patient.has_mask(name) ? patient.read_mask(name) : cv::Mat();
    const cv::Mat img = overlay(e.depth[static_cast<std::size_t>(views[k])], e.automatic[k], manual,
                                f.top, f.bottom, edges[k]);
    cv::imwrite((dir / (prefix + name + ".png")).string(), img);
  }
}

void segment_patient(const SegmentArgs& args, PatientRow& row, const fs::path& debug_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  const io::Patient patient = io::Patient::open(args.dataset, row.id);
  row.site = patient.info().site;
  const model::SegmentationEvaluation e = model::evaluate_segmentation(patient, args.params);
  const seg::FrontalSegmentation& f = e.frontal;
  row.top = f.top;
  row.bottom = f.bottom;
  row.scores = e.scores;
  row.status = e.status;
  row.message = e.message;
  if (!debug_dir.empty()) write_overlays(e, patient, debug_dir, row.id + "_");
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run_segment(const SegmentArgs& a) {
  SegmentArgs args = a;
  if (!a.stages.empty()) args.params = model::load_stages_file(a.stages).segmentation;
  args.params.validate();
  const fs::path out(args.out);
  fs::create_directories(out);
  const fs::path debug_dir = args.debug_images ? out / "debug" : fs::path();
  if (!debug_dir.empty()) fs::create_directories(debug_dir);
  std::vector<PatientRow> rows;
  for (const auto& id : dataset_patients(args.dataset, args.patients)) {
    PatientRow row;
    row.id = id;
    try {
      segment_patient(args, row, debug_dir);
    } catch (const std::exception& e) {
      row.status = "error";
      row.message = e.what();
    }
    std::string scores;
    for (std::size_t k = 0; k < kSegments.size(); ++k) {
      scores += fmt::format(" {} {}", kSegments[k],
                            row.scores[k] ? fmt::format("{:.2f}", row.scores[k]->jaccard) : "-");
    }
    fmt::print("  {:<10} {:<7} TL {:>4} BL {:>4}  Jaccard{}{}\n", row.id, row.status, row.top,
               row.bottom, scores, row.message.empty() ? "" : "  (" + row.message + ")");
    rows.push_back(std::move(row));
  }
  struct Metric {
    const char* file;
    double (*get)(const eval::MaskScores&);
  };
  const std::array<Metric, 3> metrics = {
      {{"segmentation_jaccard.csv", [](const eval::MaskScores& s) { return s.jaccard; }},
       {"segmentation_dice.csv", [](const eval::MaskScores& s) { return s.dice; }},
       {"segmentation_missing_pct.csv", [](const eval::MaskScores& s) { return s.missing_pct; }}}};
  for (const auto& m : metrics) {
    reports::ThesisTable t;
    t.header = {"patient", "from"};
    t.header.insert(t.header.end(), kSegments.begin(), kSegments.end());
    t.extra_header = {"status", "message", "top_limit_row", "bottom_limit_row"};
    for (const auto& row : rows) {
      reports::ThesisTable::Row r;
      r.labels = {row.id, row.site};
      for (const auto& s : row.scores)
        r.values.push_back(s ? std::optional<double>(m.get(*s)) : std::nullopt);
      r.extra = {row.status, row.message, std::to_string(row.top), std::to_string(row.bottom)};
      t.patients.push_back(r);
    }
    reports::write_csv(out / m.file, t.build());
  }
  // Summary in the layout of thesis table 5.2.
  reports::CsvTable summary;
  summary.header = {"segment",  "jaccard_mean",     "jaccard_std",    "dice_mean",
                    "dice_std", "missing_pct_mean", "missing_pct_std"};
  fmt::print("\n  {:<7} {:>15} {:>15} {:>18}\n", "segment", "Jaccard", "Dice", "missing area (%)");
  for (const char* name : {"wPC_F", "rPC_F", "rPC_L", "rPC_R"}) {
    const auto k = static_cast<std::size_t>(
        std::find_if(kSegments.begin(), kSegments.end(),
                     [&](const char* s) { return std::string(s) == name; }) -
        kSegments.begin());
    std::vector<double> j, d, miss;
    for (const auto& row : rows) {
      if (!row.scores[k]) continue;
      j.push_back(row.scores[k]->jaccard);
      d.push_back(row.scores[k]->dice);
      miss.push_back(row.scores[k]->missing_pct);
    }
    const auto J = eval::table_summary(j), D = eval::table_summary(d),
               M = eval::table_summary(miss);
    summary.rows.push_back({name, reports::fixed(J.average, 4), reports::fixed(J.std, 4),
                            reports::fixed(D.average, 4), reports::fixed(D.std, 4),
                            reports::fixed(M.average, 2), reports::fixed(M.std, 2)});
    fmt::print("  {:<7} {:>8.2f} ± {:.2f} {:>8.2f} ± {:.2f} {:>11.1f} ± {:.1f}\n", name, J.average,
               J.std, D.average, D.std, M.average, M.std);
  }
  reports::write_csv(out / "segmentation_summary.csv", summary);
  fmt::print("\nwrote {}/segmentation_{{jaccard,dice,missing_pct,summary}}.csv{}\n", out.string(),
             debug_dir.empty() ? "" : ", " + debug_dir.string());
  return count_failed(rows) == 0 ? 0 : 1;
}

}  // namespace

Runner add_segment_command(CLI::App& app) {
  auto args = std::make_shared<SegmentArgs>();
  auto* cmd =
      app.add_subcommand("segment",
                         "Segment the rigid torso (rPC_F, rPC_L, rPC_R) and the whole frontal view "
                         "(wPC_F) on the manually picked frames (thesis §4.3) and score them "
                         "against the manual masks (§5.2)");
  cmd->add_option("--dataset", args->dataset, "dataset folder")->required();
  cmd->add_option("--out", args->out, "output folder (created)")->required();
  cmd->add_option("--patient", args->patients, "only these patients (repeatable)");
  cmd->add_flag("--debug-images", args->debug_images,
                "write the masks drawn over the depth maps (out/debug/)");
  add_stages_option(cmd, args->stages, "the segmentation parameters");
  return [args] { return run_segment(*args); };
}

namespace {

struct AnnotateArgs {
  std::string dataset, patient, stages;
  std::vector<std::int64_t> frames;  // L F R
  model::AnnotateOptions options;
  bool html = false;
};

bool has_annotations(const io::Patient& patient) {
  if (patient.has_pose_annotations()) return true;
  for (const char* name : model::kEvaluatedSegments)
    if (patient.has_mask(name)) return true;
  return false;
}

// The page starts from the annotations on disk: the picks of poses.yaml (else the automatic
// ones) and whichever masks exist.
fs::path write_page(const io::Patient& patient, const pose::PatientPoses& poses,
                    const model::AnnotateOptions& o, const std::string& picks_from) {
  reports::AnnotationPageState st;
  st.interval_half_width = o.interval_half_width;
  st.picks_from = picks_from;
  std::optional<io::PoseAnnotations> a;
  if (patient.has_pose_annotations()) a = patient.read_pose_annotations();
  if (a && a->manual) {
    st.picks = *a->manual;
  } else if (poses.selection.ok()) {
    st.picks = poses.frame_ids;
    st.picks_from = "the automatic selection (no manual picks on disk)";
  } else {
    throw io::DatasetError(a ? patient.paths().poses_yaml : patient.paths().depth_dir,
                           "no manual picks, and the automatic selection failed (" +
                               poses.selection.message + "): give --frames and --overwrite");
  }
  for (std::size_t v = 0; v < 3; ++v) {
    st.intervals[v] = a ? a->intervals[v]
                        : io::FrameInterval{st.picks[v] - o.interval_half_width,
                                            st.picks[v] + o.interval_half_width};
  }
  for (std::size_t k = 0; k < model::kEvaluatedSegments.size(); ++k) {
    if (patient.has_mask(model::kEvaluatedSegments[k]))
      st.masks[k] = patient.read_mask(model::kEvaluatedSegments[k]);
  }
  const fs::path review = patient.paths().root / "annotations" / "review";
  fs::create_directories(review);
  const fs::path page = review / "annotate.html";
  const std::uintmax_t bytes = reports::write_annotation_page(page, patient, poses, st);
  fmt::print(
      "wrote {} ({:.1f} MB, {} frames): open it in a browser to review and edit the picks "
      "and masks; Save downloads poses.yaml and the masks\n",
      page.string(), static_cast<double>(bytes) / 1e6, poses.pairing.pairs.size());
  return page;
}

int run_annotate(const AnnotateArgs& a) {
  model::AnnotateOptions o = a.options;
  if (!a.frames.empty()) {
    if (a.frames.size() != 3) {
      fmt::print(stderr, "annotate: --frames takes three depth frame ids (left frontal right)\n");
      return 2;
    }
    o.picks = std::array<std::int64_t, 3>{a.frames[0], a.frames[1], a.frames[2]};
  }
  try {
    const model::ReconstructOptions stages =
        a.stages.empty() ? model::ReconstructOptions{} : model::load_stages_file(a.stages);
    const io::Patient patient = io::Patient::open(a.dataset, a.patient);
    std::optional<pose::PatientPoses> poses;
    if (a.html) poses = pose::select_patient_poses(patient, stages.pose, stages.pairing);
    // With --html and annotations already there (and no --overwrite), the page edits those.
    if (a.html && !o.overwrite && has_annotations(patient)) {
      fmt::print("{} has annotations: the page starts from them (--overwrite starts afresh)\n",
                 (patient.paths().root / "annotations").string());
      write_page(patient, *poses, o, "poses.yaml");
      return 0;
    }
    bool automatic = !o.picks;
    if (automatic && poses && poses->selection.ok()) o.picks = poses->frame_ids;
    const model::AnnotateResult r = model::annotate_patient(patient, stages, o);
    automatic = automatic || r.automatic_picks;
    const io::PatientPaths& paths = patient.paths();
    fmt::print("wrote {} with the picks L {} F {} R {} ({})\n", paths.poses_yaml.string(),
               r.picks[0], r.picks[1], r.picks[2],
               automatic ? "the automatic selection" : "as given");
    const io::Patient annotated = io::Patient::open(a.dataset, a.patient);
    if (r.segmentation.status != "ok") {
      fmt::print(stderr, "annotate: no masks: {}\n", r.segmentation.message);
      if (a.html)
        write_page(annotated, *poses, o, automatic ? "the automatic selection" : "--frames");
      return 1;
    }
    const fs::path review = paths.root / "annotations" / "review";
    fs::create_directories(review);
    write_overlays(r.segmentation, annotated, review, "");
    fmt::print(
        "wrote the automatic masks to {}/{{wPC_F,rPC_F,rPC_R,rPC_L}}.png and their overlays to "
        "{}/: review and correct them (8-bit PNG, 0 or 255) before S1 and `segment` use them\n",
        paths.masks_dir.string(), review.string());
    if (a.html)
      write_page(annotated, *poses, o, automatic ? "the automatic selection" : "--frames");
  } catch (const std::exception& e) {
    fmt::print(stderr, "annotate: {}\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

Runner add_annotate_command(CLI::App& app) {
  auto a = std::make_shared<AnnotateArgs>();
  auto* cmd = app.add_subcommand(
      "annotate",
      "Start a patient's manual annotations: the three picks (given, or the automatic "
      "selection's) to annotations/poses.yaml and the automatic masks of those frames to "
      "annotations/masks/, with overlays in annotations/review/, to review and correct");
  cmd->add_option("--dataset", a->dataset, "dataset folder")->required();
  cmd->add_option("--patient", a->patient, "patient id")->required();
  cmd->add_option("--frames", a->frames, "the left, frontal and right depth frame ids")
      ->expected(3);
  cmd->add_option("--interval-half-width", a->options.interval_half_width,
                  "poses.yaml's intervals: each pick +- this many frame ids")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_flag("--overwrite", a->options.overwrite, "replace existing annotations");
  cmd->add_flag(
      "--html", a->html,
      "also write annotations/review/annotate.html: a page (opened from disk) to pick the "
      "frames and paint the masks, starting from the annotations there; with annotations "
      "already there and no --overwrite, only the page is written");
  add_stages_option(cmd, a->stages, "the pose and segmentation parameters");
  return [a] { return run_annotate(*a); };
}

}  // namespace tb::app
