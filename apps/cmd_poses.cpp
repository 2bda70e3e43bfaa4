#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <numeric>

#include "apps/patient_loop.hpp"
#include "commands.hpp"
#include "eval/pose_hits.hpp"
#include "options.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/enum_names.hpp"
#include "pipeline/model/stage_options.hpp"
#include "pipeline/pose/patient_poses.hpp"
#include "reports/csv.hpp"
#include "reports/plot.hpp"
#include "reports/pose_summary.hpp"

namespace tb::app {
namespace {

namespace fs = std::filesystem;

struct PosesArgs {
  std::string dataset, out;
  std::vector<std::string> patients;
  pose::PoseParams pose;
  pairing::PairingParams pairing;
  std::string left_view_side = pose::to_string(pose::PoseParams{}.left_view_side);
  std::string criterion = pose::to_string(pose::PoseParams{}.criterion);
  std::string frontal_rule = pose::to_string(pose::PoseParams{}.frontal_rule);
  std::string lateral_rule = pose::to_string(pose::PoseParams{}.lateral_rule);
  std::string stages;              // a YAML file with `stages:`; the options below win
  std::vector<std::string> given;  // the pose options given on the command line
};

struct PatientRow {
  std::string id, site, status = "ok", message;
  int frames = 0;
  std::optional<pose::PatientPoses> result;
  std::optional<io::PoseAnnotations> annotations;
  std::array<std::optional<eval::PoseHit>, 3> hits;
};

// The option values are the enums' names (pose_selection.hpp's tables).
template <class E, std::size_t N>
E parse_option(const std::string& name, const io::EnumName<E> (&table)[N]) {
  if (const std::optional<E> v = io::value_of(table, name)) return *v;
  throw std::invalid_argument("unknown option value '" + name + "'");  // CLI11 checked it
}

void write_curve(const fs::path& dir, const PatientRow& row, const io::Patient& patient) {
  const auto& r = *row.result;
  const auto& sel = r.selection;
  reports::CsvTable t;
  // The thesis's columns keep their meaning (the closest-class area, smoothed with the sigma
  // used, and its mean); the curve the selection read, when it is another, follows.
  std::vector<double> area;
  for (const auto& m : r.measures) area.push_back(m.closest_area_px);
  const std::vector<double> area_smoothed = sel.sigma_frames > 0.0 && !area.empty()
                                                ? pose::gaussian_smooth(area, sel.sigma_frames)
                                                : std::vector<double>{};
  const std::optional<double> area_mean =
      area_smoothed.empty()
          ? std::nullopt
          : std::optional<double>(std::accumulate(area_smoothed.begin(), area_smoothed.end(), 0.0) /
                                  static_cast<double>(area_smoothed.size()));
  auto at = [](const std::vector<double>& v, std::size_t i, int digits) {
    return i < v.size() ? reports::fixed(v[i], digits) : std::string();
  };
  t.header = {"pair",
              "depth_frame_id",
              "color_frame_id",
              "area_px",
              "smoothed_px",
              "mean_px",
              "centroid_x_px",
              "selected",
              "width_px_at_1m",
              "depth_slope_mm_per_px",
              "curve_smoothed",
              "curve_level",
              "smoothed_slope",
              "frontal_curve_smoothed",
              "frontal_slope_smoothed",
              "yaw_estimate_deg"};
  for (std::size_t i = 0; i < r.pairing.pairs.size(); ++i) {
    const auto& p = r.pairing.pairs[i];
    std::string selected;
    if (sel.ok()) {
      for (const io::View v : io::kViews) {
        if (sel.index[static_cast<std::size_t>(v)] == i) selected = io::view_letter(v);
      }
    }
    const auto level = sel.smoothed.empty() ? std::nullopt : std::optional<double>(sel.level);
    t.rows.push_back({std::to_string(i), patient.depth_frames()[p.depth_index].id_text,
                      patient.color_frames()[p.color_index].id_text,
                      std::to_string(r.measures[i].closest_area_px), at(area_smoothed, i, 2),
                      reports::fixed(area_mean, 2), reports::fixed(r.measures[i].centroid_x, 2),
                      selected, reports::fixed(r.measures[i].width_px_at_1m, 2),
                      reports::fixed(r.measures[i].depth_slope_mm_per_px, 4),
                      at(sel.smoothed, i, 2), reports::fixed(level, 2), at(sel.slope, i, 4),
                      at(sel.frontal_smoothed, i, 2), at(sel.frontal_slope, i, 4),
                      at(sel.yaw_deg, i, 1)});
  }
  reports::write_csv(dir / (row.id + ".csv"), t);
  if (sel.area.empty()) return;
  reports::LinePlot plot;
  plot.title = row.id + ": " + pose::to_string(sel.criterion) + " (thesis figure 4.7)";
  plot.x_label = "paired frame";
  plot.y_label = "area (px)";
  plot.series.push_back({"area", sel.area, {200, 120, 30}, 1});
  plot.series.push_back(
      {fmt::format("smoothed (sigma {:g})", sel.sigma_frames), sel.smoothed, {40, 40, 220}, 2});
  if (!sel.frontal_smoothed.empty() && sel.frontal_sigma_frames != sel.sigma_frames) {
    plot.series.push_back({fmt::format("frontal rule's (sigma {:g})", sel.frontal_sigma_frames),
                           sel.frontal_smoothed,
                           {150, 60, 200},
                           1});
  }
  plot.series.push_back(
      {"lateral level", std::vector<double>(sel.area.size(), sel.level), {0, 140, 255}, 1});
  if (sel.ok()) {
    plot.markers.push_back({"L", static_cast<double>(sel.index[0]), {120, 60, 60}});
    plot.markers.push_back({"F", static_cast<double>(sel.index[1]), {160, 40, 160}});
    plot.markers.push_back({"R", static_cast<double>(sel.index[2]), {60, 120, 60}});
  }
  if (row.annotations) {
    // The annotated intervals, as pair positions, drawn as thin markers at their bounds.
    for (const io::View v : io::kViews) {
      const auto& iv = row.annotations->interval(v);
      for (std::size_t i = 0; i < r.pairing.pairs.size(); ++i) {
        const auto id = patient.depth_frames()[r.pairing.pairs[i].depth_index].id;
        if (id == iv.first || id == iv.last) {
          plot.markers.push_back({"", static_cast<double>(i), {190, 190, 190}});
        }
      }
    }
  }
  reports::write_line_plot_png(dir / (row.id + ".png"), plot);
}

int run_poses(const PosesArgs& a) {
  PosesArgs args = a;
  const model::ReconstructOptions stages =
      a.stages.empty() ? model::ReconstructOptions{} : model::load_stages_file(a.stages);
  args.pose = stages.pose;
  args.pairing = stages.pairing;
  auto given = [&](const char* name) {
    return std::find(a.given.begin(), a.given.end(), name) != a.given.end();
  };
  if (given("--kmeans-classes")) args.pose.kmeans_classes = a.pose.kmeans_classes;
  if (given("--sigma")) args.pose.smoothing_sigma_frames = a.pose.smoothing_sigma_frames;
  if (given("--max-gap-ms")) args.pairing.max_gap_ms = a.pairing.max_gap_ms;
  if (given("--lateral-level")) args.pose.lateral_level = a.pose.lateral_level;
  if (given("--frontal-level")) args.pose.frontal_level = a.pose.frontal_level;
  if (given("--frontal-sigma")) args.pose.frontal_sigma_frames = a.pose.frontal_sigma_frames;
  if (given("--out-of-frame-tolerance-pct"))
    args.pose.out_of_frame_tolerance_pct = a.pose.out_of_frame_tolerance_pct;
  if (given("--left-view-side"))
    args.pose.left_view_side = parse_option(args.left_view_side, pose::kLeftViewSideNames);
  if (given("--criterion"))
    args.pose.criterion = parse_option(args.criterion, pose::kPoseCriterionNames);
  if (given("--frontal-rule"))
    args.pose.frontal_rule = parse_option(args.frontal_rule, pose::kFrontalRuleNames);
  if (given("--lateral-rule"))
    args.pose.lateral_rule = parse_option(args.lateral_rule, pose::kLateralRuleNames);
  if (given("--lateral-yaw")) args.pose.lateral_yaw_deg = a.pose.lateral_yaw_deg;
  args.pose.validate();
  args.pairing.validate();
  const fs::path out(args.out);
  fs::create_directories(out / "pose_curves");
  const auto ids = dataset_patients(args.dataset, args.patients);
  std::vector<PatientRow> rows;
  for (const auto& id : ids) {
    PatientRow row;
    row.id = id;
    try {
      const io::Patient patient = io::Patient::open(args.dataset, id);
      row.site = patient.info().site;
      row.frames = static_cast<int>(patient.depth_frames().size());
      row.result = pose::select_patient_poses(patient, args.pose, args.pairing);
      const auto& sel = row.result->selection;
      if (patient.has_pose_annotations()) row.annotations = patient.read_pose_annotations();
      if (!sel.ok()) {
        row.status = pose::to_string(sel.status);
        row.message = sel.message;
      } else if (row.annotations) {
        for (const io::View v : io::kViews) {
          const auto& iv = row.annotations->interval(v);
          row.hits[static_cast<std::size_t>(v)] = eval::evaluate_pose(
              row.result->frame_ids[static_cast<std::size_t>(v)], iv.first, iv.last, row.frames);
        }
      }
      write_curve(out / "pose_curves", row, patient);
    } catch (const std::exception& e) {
      row.status = "error";
      row.message = e.what();
    }
    const double seconds =
        row.result ? (row.result->read_ms + row.result->select_ms) / 1000.0 : 0.0;
    fmt::print(
        "  {:<10} {:<14} {}\n", row.id, row.status,
        row.status == "ok"
            ? fmt::format(
                  "L {} F {} R {}  ({} of {} frames paired; {:.2f} s: read {:.2f}, select {:.2f})",
                  row.result->frame_ids[0], row.result->frame_ids[1], row.result->frame_ids[2],
                  row.result->pairing.report.paired, row.frames, seconds,
                  row.result->read_ms / 1000.0, row.result->select_ms / 1000.0)
            : row.message);
    rows.push_back(std::move(row));
  }

  // pose_selection.csv: thesis table B.1 (a miss's signed distance in frames; empty = hit).
  reports::ThesisTable b1;
  b1.header = {"patient", "from", "left", "frontal", "right", "frames", "processing_time_s"};
  b1.extra_header = {"status",
                     "message",
                     "left_frame",
                     "frontal_frame",
                     "right_frame",
                     "paired",
                     "rejected",
                     "depth_repeats_dropped",
                     "color_repeats_dropped",
                     "read_time_s",
                     "select_time_s"};
  std::array<std::vector<eval::PoseHit>, 3> per_view;
  for (const auto& row : rows) {
    reports::ThesisTable::Row r;
    r.labels = {row.id, row.site};
    for (const io::View v : io::kViews) {
      const auto& h = row.hits[static_cast<std::size_t>(v)];
      r.values.push_back(h && !h->hit
                             ? std::optional<double>(static_cast<double>(h->distance_frames))
                             : std::nullopt);
      if (h) {
        per_view[static_cast<std::size_t>(v)].push_back(*h);
      } else if (row.annotations || row.status == "error") {
        // An annotated patient whose selection failed counts as a miss for every pose.
        per_view[static_cast<std::size_t>(v)].push_back(eval::no_selection());
      }
    }
    r.values.push_back(row.frames > 0 ? std::optional<double>(row.frames) : std::nullopt);
    r.values.push_back(
        row.result ? std::optional<double>((row.result->read_ms + row.result->select_ms) / 1000.0)
                   : std::nullopt);
    r.extra = {row.status, row.message};
    if (row.result && row.result->selection.ok()) {
      for (int v = 0; v < 3; ++v)
        r.extra.push_back(std::to_string(row.result->frame_ids[static_cast<std::size_t>(v)]));
    } else {
      r.extra.insert(r.extra.end(), 3, "");
    }
    if (row.result) {
      const auto& rep = row.result->pairing.report;
      r.extra.push_back(std::to_string(rep.paired));
      r.extra.push_back(std::to_string(rep.rejected));
      r.extra.push_back(std::to_string(rep.depth_repeats_dropped));
      r.extra.push_back(std::to_string(rep.color_repeats_dropped));
      r.extra.push_back(reports::fixed(row.result->read_ms / 1000.0, 3));
      r.extra.push_back(reports::fixed(row.result->select_ms / 1000.0, 3));
    }
    b1.patients.push_back(r);
  }
  b1.decimals = 2;
  reports::write_csv(out / "pose_selection.csv", b1.build());

  // pose_summary.csv: thesis table 5.1.
  reports::CsvTable summary;
  summary.header = reports::pose_summary_header();
  fmt::print("\n  {:<8} {:>14} {:>13} {:>26} {:>9}\n", "pose", "success (%)", "95 % interval",
             "distance error (%)", "patients");
  for (const io::View v : {io::View::Frontal, io::View::Right, io::View::Left}) {
    const eval::PoseRate rate = eval::summarise_poses(per_view[static_cast<std::size_t>(v)]);
    const std::string name = v == io::View::Frontal ? "Frontal"
                             : v == io::View::Right ? "Right"
                                                    : "Left";
    summary.rows.push_back(reports::pose_summary_row(name, rate));
    fmt::print("  {:<8} {:>14.1f} {:>6.1f}-{:<6.1f} {:>19.1f} ± {:<4.1f} {:>9}\n", name,
               rate.success_rate_pct, rate.success_ci95_lo_pct, rate.success_ci95_hi_pct,
               rate.distance_error_mean_pct, rate.distance_error_std_pct, rate.patients);
  }
  reports::write_csv(out / "pose_summary.csv", summary);
  fmt::print("\nwrote {}, {}, {}\n", (out / "pose_selection.csv").string(),
             (out / "pose_summary.csv").string(), (out / "pose_curves").string());
  return count_failed(rows) == 0 ? 0 : 1;
}

}  // namespace

Runner add_poses_command(CLI::App& app) {
  auto args = std::make_shared<PosesArgs>();
  auto* cmd =
      app.add_subcommand("poses",
                         "Select the left, frontal and right poses of every patient (thesis §4.2) "
                         "and score them against the annotated intervals (§5.1)");
  cmd->add_option("--dataset", args->dataset, "dataset folder")->required();
  cmd->add_option("--out", args->out, "output folder (created)")->required();
  cmd->add_option("--patient", args->patients, "only these patients (repeatable)");
  cmd->add_option("--kmeans-classes", args->pose.kmeans_classes, "k-means depth classes per frame")
      ->capture_default_str()
      ->check(CLI::Range(2, 16));
  cmd->add_option("--sigma", args->pose.smoothing_sigma_frames,
                  "Gaussian smoothing of the area curve (frames)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1000.0));
  cmd->add_option("--max-gap-ms", args->pairing.max_gap_ms,
                  "largest depth-color timestamp gap of a pair (ms)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10000.0));
  cmd->add_option("--left-view-side", args->left_view_side,
                  "right|left: the lateral view whose silhouette centroid is nearer this image "
                  "border is Left (the thesis: right); depth_slope: the view whose depth falls "
                  "towards the image's right is Left")
      ->capture_default_str()
      ->check(CLI::IsMember(io::names_of(pose::kLeftViewSideNames)));
  cmd->add_option("--criterion", args->criterion,
                  "the per-frame curve: closest_class (the thesis's k-means area) or "
                  "silhouette_width")
      ->capture_default_str()
      ->check(CLI::IsMember(io::names_of(pose::kPoseCriterionNames)));
  cmd->add_option("--lateral-level", args->pose.lateral_level,
                  "silhouette_width: the lateral poses' level, a fraction of the curve's range")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 0.99));
  cmd->add_option("--lateral-rule", args->lateral_rule,
                  "level_yaw (level's pick where its yaw estimate lies in 22-48 deg, else "
                  "yaw's), yaw (each frame's yaw from her width by an elliptic cross-section; the "
                  "frame nearest --lateral-yaw on each side) or level (the width curve's "
                  "crossings of --lateral-level, or the closest-class curve's of its mean: the "
                  "thesis)")
      ->capture_default_str()
      ->check(CLI::IsMember(io::names_of(pose::kLateralRuleNames)));
  cmd->add_option("--lateral-yaw", args->pose.lateral_yaw_deg,
                  "lateral rule yaw: the lateral poses' yaw (deg; the intervals are 20-50)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 89.0));
  cmd->add_option("--frontal-rule", args->frontal_rule,
                  "midpoint (the thesis), level (the midpoint of a higher level's crossings), "
                  "level_slope (between those crossings, where the depth slope is midway between "
                  "its values at them) or symmetry (the depth slope's sign change)")
      ->capture_default_str()
      ->check(CLI::IsMember(io::names_of(pose::kFrontalRuleNames)));
  cmd->add_option("--frontal-level", args->pose.frontal_level,
                  "frontal rule level: its level, a fraction of the curve's range")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 0.99));
  cmd->add_option("--frontal-sigma", args->pose.frontal_sigma_frames,
                  "frontal rule level: the Gaussian sigma (frames) of its curve, at most --sigma")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1000.0));
  cmd->add_option("--out-of-frame-tolerance-pct", args->pose.out_of_frame_tolerance_pct,
                  "share of the patient's rows that may reach a side border in the frontal frame")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  add_stages_option(cmd, args->stages, "the pose and pairing parameters",
                    "the options above, when given, win");
  return [args, cmd] {
    for (const char* o :
         {"--kmeans-classes", "--sigma", "--max-gap-ms", "--left-view-side", "--criterion",
          "--lateral-level", "--frontal-rule", "--frontal-level", "--frontal-sigma",
          "--out-of-frame-tolerance-pct", "--lateral-rule", "--lateral-yaw"}) {
      if (cmd->count(o) > 0) args->given.emplace_back(o);
    }
    return run_poses(*args);
  };
}

}  // namespace tb::app
