// The report's thesis tables (B.1-B.24) and figures 5.1-5.4, beside the thesis's numbers.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "eval/pose_hits.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/registration/method.hpp"
#include "reports/compare.hpp"
#include "reports/plot.hpp"
#include "reports/pose_summary.hpp"
#include "reports/report_writer.hpp"

namespace tb::reports::report_detail {

const char* kViewNames[3] = {"left", "frontal", "right"};

void Writer::poses() {
  const bool ind = set == ThesisSet::Independent;
  const std::string b_id = ind ? "B_2" : "B_1", s_id = ind ? "5_4" : "5_1";
  ThesisTable b;
  b.header = {"patient", "from", "left", "frontal", "right", "frames", "processing_time_s"};
  b.extra_header = {"status", "message", "left_frame", "frontal_frame", "right_frame"};
  std::array<std::vector<eval::PoseHit>, 3> hits;
  for (const auto& p : run.patients) {
    const ResultRow* r = run.patient_row(p);
    ThesisTable::Row row;
    row.labels = {p, site(p)};
    for (int v = 0; v < 3; ++v) {
      const std::string n = kViewNames[v];
      const Opt hit = r->number("pose_hit_" + n);
      const Opt dist = r->number("pose_distance_" + n + "_frames");
      row.values.push_back(hit && *hit == 0.0 ? dist : Opt());
      if (hit) {
        eval::PoseHit h;
        h.hit = *hit != 0.0;
        h.selected = dist.has_value();
        h.distance_frames = dist ? static_cast<std::int64_t>(*dist) : 0;
        h.distance_pct = r->number("pose_distance_" + n + "_pct").value_or(0.0);
        hits[static_cast<std::size_t>(v)].push_back(h);
      } else if (patient_status(p).first != "ok") {
        hits[static_cast<std::size_t>(v)].push_back(eval::no_selection());
      }
    }
    row.values.push_back(r->number("footage_frames"));
    const Opt t = r->number("time_poses_ms");
    row.values.push_back(t ? Opt(*t / 1000.0) : Opt());
    const auto [status, message] = patient_status(p);
    row.extra = {status, message, r->text("frame_left"), r->text("frame_frontal"),
                 r->text("frame_right")};
    b.patients.push_back(row);
  }
  write_table("table_" + b_id, b.build());

  CsvTable s;
  s.header = pose_summary_header();
  CsvTable cmp;
  cmp.header = {"pose", "success (%)",        "95 % interval", "thesis",
                "Δ",    "distance error (%)", "thesis"};
  const auto ref = reference(s_id);
  for (const int v : {1, 2, 0}) {  // Frontal, Right, Left: the thesis's row order
    const eval::PoseRate rate = eval::summarise_poses(hits[static_cast<std::size_t>(v)]);
    const std::string name = v == 1 ? "Frontal" : v == 2 ? "Right" : "Left";
    s.rows.push_back(pose_summary_row(name, rate));
    Opt t_rate;
    std::string t_err = "–";
    if (ref) {
      if (const auto* row = ref->row(name)) {
        if (row->size() > 1) t_rate = parse_plus_minus((*row)[1]).first;
        if (row->size() > 2) t_err = (*row)[2];
      }
    }
    cmp.rows.push_back(
        {name, fixed(rate.success_rate_pct, 1),
         fixed(rate.success_ci95_lo_pct, 1) + "–" + fixed(rate.success_ci95_hi_pct, 1),
         f2(t_rate, 1), diff(rate.success_rate_pct, t_rate, 1),
         pm(rate.distance_error_mean_pct, rate.distance_error_std_pct, 1), t_err});
  }
  write_table("table_" + s_id, s);
  heading(fmt::format("Pose selection (thesis table {})", ind ? "5.4" : "5.1"));
  table(fmt::format("Success: the selected frame lies in the annotated interval; the 95 % "
                    "interval of the rate is Wilson's (a thesis rate inside it is not a "
                    "difference the patients can show); the distance error of the misses is a "
                    "percentage of the footage (per patient: `tables/table_{}.csv`, as thesis "
                    "table {}).",
                    b_id, ind ? "B.2" : "B.1"),
        cmp);
}

void Writer::segmentation() {
  const bool ind = set == ThesisSet::Independent;
  const std::array<std::string, 3> ids = ind ? std::array<std::string, 3>{"B_6", "B_7", "B_8"}
                                             : std::array<std::string, 3>{"B_3", "B_4", "B_5"};
  const std::array<std::string, 3> metrics = {"jaccard", "dice", "missing_area"};
  const std::array<std::string, 4> segs = {"wPC_F", "rPC_F", "rPC_R", "rPC_L"};
  // per metric, per segment: the patients' values
  std::array<std::array<std::vector<double>, 4>, 3> values;
  for (std::size_t m = 0; m < 3; ++m) {
    ThesisTable t;
    t.header = {"patient", "from", "wPC_F", "rPC_F", "rPC_R", "rPC_L"};
    t.extra_header = {"status", "message"};
    for (const auto& p : run.patients) {
      const ResultRow* r = run.patient_row(p);
      ThesisTable::Row row;
      row.labels = {p, site(p)};
      for (std::size_t k = 0; k < 4; ++k) {
        const std::string col =
            metrics[m] + "_" + segs[k] + (metrics[m] == "missing_area" ? "_pct" : "");
        const Opt v = r->number(col);
        row.values.push_back(v);
        if (v) values[m][k].push_back(*v);
      }
      const auto [status, message] = patient_status(p);
      row.extra = {status, message};
      t.patients.push_back(row);
    }
    write_table("table_" + ids[m], t.build());
  }
  // Summary (thesis table 5.2 / 5.5 layout; the thesis's values from the per-patient tables,
  // whose lateral labels are consistent with their rows; see thesis_reference/README.md).
  CsvTable s;
  s.header = {"segment",  "jaccard_mean",          "jaccard_std",          "dice_mean",
              "dice_std", "missing_area_mean_pct", "missing_area_std_pct", "patients"};
  CsvTable cmp;
  cmp.header = {"segment", "Jaccard", "thesis",      "Δ",      "Dice",
                "thesis",  "Δ",       "missing (%)", "thesis", "Δ"};
  std::array<std::optional<ReferenceTable>, 3> refs = {reference(ids[0]), reference(ids[1]),
                                                       reference(ids[2])};
  for (const std::size_t k : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{2}}) {
    CsvRow row = {segs[k]}, c = {segs[k]};
    for (std::size_t m = 0; m < 3; ++m) {
      const auto& v = values[m][k];
      const eval::TableSummary sum = eval::table_summary(v);
      const Opt mean = v.empty() ? Opt() : Opt(sum.average);
      const Opt sd = v.empty() ? Opt() : Opt(sum.std);
      const int d = m == 2 ? 2 : 4;
      row.push_back(fixed(mean, d));
      row.push_back(fixed(sd, d));
      Opt t_mean, t_sd;
      if (refs[m]) {
        const int col = static_cast<int>(k) + 2;  // patient, from, then the four segments
        t_mean = refs[m]->number("Average", col);
        t_sd = refs[m]->number("Standard deviation", col);
      }
      const int shown = m == 2 ? 1 : 2;
      c.push_back(pm(mean, sd, shown));
      c.push_back(pm(t_mean, t_sd, shown));
      c.push_back(diff(mean, t_mean, shown));
    }
    row.push_back(std::to_string(values[0][k].size()));
    s.rows.push_back(row);
    cmp.rows.push_back(c);
  }
  write_table(ind ? "table_5_5" : "table_5_2", s);
  heading(fmt::format("Segmentation (thesis table {})", ind ? "5.5" : "5.2"));
  table(fmt::format("The automatic segmentation on the manually picked frames against the manual "
                    "masks, mean ± population standard deviation over the patients (per patient: "
                    "`tables/table_{}.csv` … `table_{}.csv`). The thesis's values are those of "
                    "its tables {} … {}.",
                    ids[0], ids[2], ind ? "B.6" : "B.3", ind ? "B.8" : "B.5"),
        cmp);
}

// One box of a strip plot: a scenario x method's per-patient values and the thesis's average.
struct Spread {
  std::string label;
  std::vector<double> values;
  Opt thesis;
  bool gap_before = false;  // a new scenario starts here
};

// A box-and-strip plot (gnuplot): per box, each patient as a point, the p25-p75 box with the
// median line and min-max whiskers, and the thesis's average as a red diamond.
std::string strip_plot_script(const std::string& title, const std::string& unit,
                              const std::vector<Spread>& boxes, bool log_y) {
  std::string points, stats, thesis, tics;
  double x = 0.0;
  for (const Spread& b : boxes) {
    x += b.gap_before ? 1.6 : 1.0;
    tics += fmt::format("{}\"{}\" {:.1f}", tics.empty() ? "" : ", ", gnuplot_quote(b.label), x);
    std::vector<double> v = b.values;
    std::sort(v.begin(), v.end());
    for (std::size_t i = 0; i < b.values.size(); ++i) {
      const double n = static_cast<double>(b.values.size());
      const double jitter = n > 1 ? (static_cast<double>(i) / (n - 1.0) - 0.5) * 0.34 : 0.0;
      points += fmt::format("{:.3f} {:.6g}\n", x + jitter, b.values[i]);
    }
    if (!v.empty()) {
      const auto q = [&](double p) { return eval::percentile_sorted(v, p); };
      stats += fmt::format("{:.1f} {:.6g} {:.6g} {:.6g} {:.6g} {:.6g}\n", x, q(25), v.front(),
                           v.back(), q(75), q(50));
    }
    if (b.thesis) thesis += fmt::format("{:.1f} {:.6g}\n", x, *b.thesis);
  }
  std::string s;
  s += "$points << EOD\n" + points + "EOD\n$boxes << EOD\n" + stats + "EOD\n";
  s += "$thesis << EOD\n" + (thesis.empty() ? std::string("NaN NaN\n") : thesis) + "EOD\n";
  s += fmt::format("set title \"{}\"\nset ylabel \"{}\"\n", gnuplot_quote(title),
                   gnuplot_quote(unit));
  s += "set xtics rotate by -40 nomirror (" + tics + ")\n";
  s += fmt::format("set xrange [0.3:{:.1f}]\n", x + 0.7);
  s += "set grid ytics lc rgb \"#dddddd\"\nset key outside top center horizontal\n";
  s += "set boxwidth 0.55\nset bmargin 5\n";
  s += log_y ? "set logscale y\nset format y \"%g\"\n" : "set format y \"%g\"\n";
  s += "plot $boxes using 1:2:3:4:5 with candlesticks whiskerbars 0.5 lc rgb \"#4060c0\" "
       "title \"p25-p75, min-max\", \\\n"
       "     $boxes using 1:6:6:6:6 with candlesticks lc rgb \"#4060c0\" lw 2 notitle, \\\n"
       "     $points using 1:2 with points pt 7 ps 0.55 lc rgb \"#303030\" title \"patients\", "
       "\\\n"
       "     $thesis using 1:2 with points pt 13 ps 1.5 lc rgb \"#d02020\" "
       "title \"thesis average\"\n";
  return s;
}

struct RegMetric {
  const char* first_table;  // B.9, B.13, B.17, B.21: the S1 table; S2-S4 follow
  int first_number;
  const char* column;
  double scale;  // results.csv unit -> the thesis's unit
  const char* title;
  const char* unit;
  const char* figure;
};

const RegMetric kRegMetrics[] = {
    {"B_9", 9, "time_registration_ms", 1e-3, "Registration time", "s", "fig_5_1"},
    {"B_13", 13, "mean_ref_to_model_mm", 1.0, "Mean distance, reference (3dMD) to model", "mm",
     "fig_5_2"},
    {"B_17", 17, "mean_model_to_ref_mm", 1.0, "Mean distance, model to reference (3dMD)", "mm",
     "fig_5_3"},
    {"B_21", 21, "hausdorff_ref_to_model_mm", 1.0, "Hausdorff distance, reference (3dMD) to model",
     "mm", "fig_5_4"},
};

// What the distance tables stand on: which patients had no reference scan (their distance cells
// are empty, and an all-empty table says why), and which references were aligned by ICP
// because the dataset gave no T_frontal_reference.txt.
void Writer::reference_notice() {
  std::vector<std::string> without, aligned, failed;
  std::vector<double> medians;
  bool any_ok = false, by_landmarks = false;
  for (const auto& p : run.patients) {
    bool ok = false, measured = false, icp = false, placement_failed = false;
    for (const auto& sc : run.scenarios) {
      for (const auto& m : run.methods) {
        const ResultRow* c = run.cell(p, sc, m);
        if (!c || c->text("status") != "ok") continue;
        ok = true;
        measured = measured || c->number("mean_ref_to_model_mm").has_value();
        const std::string how = c->text("reference_alignment");
        placement_failed = placement_failed || how == "failed";
        if (how == "icp" || how == "landmarks_icp") {
          by_landmarks = by_landmarks || how == "landmarks_icp";
          icp = true;
          if (const Opt v = c->number("reference_alignment_median_mm")) medians.push_back(*v);
        }
      }
    }
    any_ok = any_ok || ok;
    if (placement_failed) failed.push_back(p);
    if (ok && !measured && !placement_failed) without.push_back(p);
    if (icp) aligned.push_back(p);
  }
  const auto list = [](const std::vector<std::string>& v) {
    std::string o;
    for (const auto& x : v) o += (o.empty() ? "" : ", ") + x;
    return o;
  };
  if (!any_ok) {
    text("No cell finished, so the tables below are empty (see \"Failed cells\").");
    return;
  }
  if (!without.empty() && without.size() == run.patients.size()) {
    text(
        "No distances: no patient's dataset has `ground_truth/reference.ply`, so the distance "
        "tables below are empty; the transform errors need `ground_truth/frames.csv`.");
  } else if (!without.empty()) {
    text("No reference scan (`ground_truth/reference.ply`), so no distances, for: " +
         list(without) + ".");
  }
  if (!failed.empty()) {
    text(
        "The reference placement failed (`reference_alignment` failed: the frontal view's "
        "median distance to the reference above its bound, or too little of the view over it; "
        "the cells' notes say which) for some scenarios of: " +
        list(failed) + ". Those cells have no distances rather than wrong ones.");
  }
  if (!aligned.empty()) {
    std::sort(medians.begin(), medians.end());
    text(fmt::format(
        "The references of {} had no `ground_truth/T_frontal_reference.txt`: each was aligned to "
        "every scenario's frontal view by principal axes, a turn search and ICP "
        "(`reference_alignment` icp{}), the frontal view's median distance to it after the "
        "alignment {:.2f}–{:.2f} mm.{}",
        list(aligned),
        by_landmarks ? "; or from `ground_truth/landmarks.yaml`'s landmarks, then ICP: "
                       "landmarks_icp"
                     : "",
        medians.empty() ? 0.0 : medians.front(), medians.empty() ? 0.0 : medians.back(),
        aligned.size() + without.size() < run.patients.size()
            ? " The other patients' were placed with their transform."
            : ""));
  }
}

void Writer::registration_tables() {
  heading(
      "Registration and the model against the reference (thesis tables B.9–B.24, figures "
      "5.1–5.4)");
  text(
      "Per patient and method, one table per scenario and metric in `tables/` (thesis layout: a "
      "row per patient, then Average / Median / Standard deviation; a failed cell is empty and "
      "named in the `failed` column). Below: the Average and Median rows beside the thesis's. "
      "Times are the registration of both lateral views (pre-alignment, coarse and fine ICP), in "
      "seconds.");
  reference_notice();
  for (const RegMetric& rm : kRegMetrics) {
    CsvTable cmp;
    cmp.header = {"scenario", "method", "average", "thesis", "Δ", "median", "thesis", "Δ", "cells"};
    std::vector<Spread> boxes;
    for (const auto& sc : run.scenarios) {
      const int k = thesis_scenario(sc);
      const std::string id =
          k >= 0 ? fmt::format("B_{}", rm.first_number + k) : std::string(rm.column) + "_" + sc;
      ThesisTable t;
      t.header = {"patient", "from"};
      t.header.insert(t.header.end(), run.methods.begin(), run.methods.end());
      t.extra_header = {"failed"};
      t.decimals = rm.scale == 1.0 ? 3 : 2;
      std::vector<std::vector<double>> per_method(run.methods.size());
      for (const auto& p : run.patients) {
        ThesisTable::Row row;
        row.labels = {p, site(p)};
        std::string failed;
        for (std::size_t m = 0; m < run.methods.size(); ++m) {
          const ResultRow* c = run.cell(p, sc, run.methods[m]);
          Opt v;
          if (c && c->text("status") == "ok") {
            v = c->number(rm.column);
            if (v) *v *= rm.scale;
          } else {
            failed += (failed.empty() ? "" : "; ") + run.methods[m] + ": " +
                      (c ? c->text("message") : "missing");
          }
          row.values.push_back(v);
          if (v) per_method[m].push_back(*v);
        }
        row.extra = {failed};
        t.patients.push_back(row);
      }
      write_table("table_" + id, t.build());
      const auto ref = k >= 0 ? reference(id) : std::nullopt;
      for (std::size_t m = 0; m < run.methods.size(); ++m) {
        const auto& v = per_method[m];
        const eval::TableSummary sum = eval::table_summary(v);
        const Opt avg = v.empty() ? Opt() : Opt(sum.average),
                  med = v.empty() ? Opt() : Opt(sum.median);
        Opt t_avg, t_med;
        if (ref) {
          const int col = ref->column(run.methods[m]);
          t_avg = ref->number("Average", col);
          t_med = ref->number("Median", col);
        }
        const int d = rm.scale == 1.0 ? 2 : 1;
        cmp.rows.push_back({sc, run.methods[m], f2(avg, d), f2(t_avg, d), diff(avg, t_avg, d),
                            f2(med, d), f2(t_med, d), diff(med, t_med, d),
                            fmt::format("{}/{}", v.size(), run.patients.size())});
        boxes.push_back({sc + " " + run.methods[m], v, t_avg, m == 0 && !boxes.empty()});
      }
    }
    heading(std::string(rm.title) + " (" + rm.unit + ")", 3);
    table(fmt::format("Thesis tables B.{}–B.{}.", rm.first_number, rm.first_number + 3), cmp);
    figure(
        rm.figure,
        strip_plot_script(std::string(rm.title) + ", per patient", rm.unit, boxes, rm.scale != 1.0),
        std::string(rm.title) +
            ": each patient a point, the box p25–p75 with the median, "
            "the whiskers min–max, the thesis's average a red diamond");
  }
}

void Writer::extra_tables() {
  heading("Beyond the thesis: transform errors and distance percentiles");
  text(
      "The synthetic datasets know the true motion of every view (`ground_truth/frames.csv`): "
      "the rotation error of each lateral view's estimated transform, and its translation error "
      "at the lateral cloud's centroid. Over the lateral views (two per patient) of the cells "
      "that finished.");
  CsvTable te;
  te.header = {"scenario",
               "method",
               "views",
               "rotation_error_mean_deg",
               "rotation_error_median_deg",
               "rotation_error_p90_deg",
               "translation_error_mean_mm",
               "translation_error_median_mm",
               "translation_error_p90_mm",
               "views_within_2deg_10mm"};
  CsvTable pc;
  pc.header = {"scenario",
               "method",
               "cells",
               "median_ref_to_model_mm",
               "p95_ref_to_model_mm",
               "rms_ref_to_model_mm",
               "median_model_to_ref_mm",
               "p95_model_to_ref_mm",
               "hausdorff_mm"};
  for (const auto& sc : run.scenarios) {
    for (const auto& m : run.methods) {
      std::vector<double> rot, tr;
      int within = 0;
      std::map<std::string, std::vector<double>> d;
      for (const ResultRow* c : run.ok_cells(sc, m)) {
        for (const char* side : {"left", "right"}) {
          const Opt r = c->number(std::string("rotation_error_") + side + "_deg");
          const Opt t = c->number(std::string("translation_error_") + side + "_mm");
          if (!r || !t) continue;
          rot.push_back(*r);
          tr.push_back(*t);
          if (*r <= 2.0 && *t <= 10.0) ++within;
        }
        for (const char* col :
             {"median_ref_to_model_mm", "p95_ref_to_model_mm", "rms_ref_to_model_mm",
              "median_model_to_ref_mm", "p95_model_to_ref_mm", "hausdorff_mm"}) {
          if (const Opt v = c->number(col)) d[col].push_back(*v);
        }
      }
      auto stat = [](std::vector<double> v, double q) -> Opt {
        if (v.empty()) return std::nullopt;
        std::sort(v.begin(), v.end());
        return eval::percentile_sorted(v, q);
      };
      te.rows.push_back({sc, m, std::to_string(rot.size()), fixed(mean_of(rot), 2),
                         fixed(stat(rot, 50), 2), fixed(stat(rot, 90), 2), fixed(mean_of(tr), 2),
                         fixed(stat(tr, 50), 2), fixed(stat(tr, 90), 2),
                         rot.empty() ? "" : fmt::format("{}/{}", within, rot.size())});
      pc.rows.push_back(
          {sc, m, std::to_string(d["hausdorff_mm"].size()),
           fixed(mean_of(d["median_ref_to_model_mm"]), 2),
           fixed(mean_of(d["p95_ref_to_model_mm"]), 2), fixed(mean_of(d["rms_ref_to_model_mm"]), 2),
           fixed(mean_of(d["median_model_to_ref_mm"]), 2),
           fixed(mean_of(d["p95_model_to_ref_mm"]), 2), fixed(mean_of(d["hausdorff_mm"]), 2)});
    }
  }
  write_table("transform_errors", te);
  write_table("distance_percentiles", pc);
  table("Transform errors per scenario and method (`tables/transform_errors.csv`).", te);
  table(
      "Distance percentiles, averaged over the patients (`tables/distance_percentiles.csv`): "
      "the thesis gave only the means and the Hausdorff distance.",
      pc);
  // Coverage-aware scores (schema 3; empty for older runs).
  const std::vector<std::string> cols = {"mean_model_to_ref_footprint_mm",
                                         "footprint_model_points_pct",
                                         "precision_2mm_pct",
                                         "recall_2mm_pct",
                                         "fscore_2mm_pct",
                                         "precision_5mm_pct",
                                         "recall_5mm_pct",
                                         "fscore_5mm_pct",
                                         "precision_10mm_pct",
                                         "recall_10mm_pct",
                                         "fscore_10mm_pct"};
  const CsvTable cov = averages(cols);
  if (cov.rows.empty()) return;
  write_table("coverage_scores", cov);
  table(
      "Registration apart from coverage (`tables/coverage_scores.csv`, averages over the "
      "patients; docs/metrics.md): model→reference over the model points inside the reference's "
      "footprint (closest reference point not on its boundary and within 20 mm) and their share "
      "of the model; precision (model points within τ of the reference), recall (reference "
      "points within τ of the model: the reference's coverage) and their F-score at τ = 2, 5 "
      "and 10 mm, in %, as Tanks and Temples scores reconstructions.",
      cov);
}

CsvTable Writer::averages(const std::vector<std::string>& cols) const {
  CsvTable t;
  t.header = {"scenario", "method", "cells"};
  t.header.insert(t.header.end(), cols.begin(), cols.end());
  bool any = false;
  for (const auto& sc : run.scenarios) {
    for (const auto& m : run.methods) {
      std::vector<std::vector<double>> v(cols.size());
      for (const ResultRow* c : run.ok_cells(sc, m)) {
        for (std::size_t i = 0; i < cols.size(); ++i) {
          if (const Opt x = c->number(cols[i])) v[i].push_back(*x);
        }
      }
      CsvRow row = {sc, m, std::to_string(v[0].size())};
      for (const auto& x : v) row.push_back(fixed(mean_of(x), 2));
      any = any || !v[0].empty();
      t.rows.push_back(std::move(row));
    }
  }
  if (!any) t.rows.clear();
  return t;
}

}  // namespace tb::reports::report_detail
