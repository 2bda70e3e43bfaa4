#include "reports/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "eval/pose_hits.hpp"
#include "eval/summary.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/registration/method.hpp"
#include "reports/compare.hpp"
#include "reports/csv.hpp"
#include "reports/gnuplot.hpp"
#include "reports/plot.hpp"
#include "reports/pose_summary.hpp"
#include "reports/results.hpp"
#include "reports/thesis_reference.hpp"

namespace tb::reports {
namespace {

namespace fs = std::filesystem;
using Opt = std::optional<double>;

// ---------------------------------------------------------------------------------------------
// The run, indexed.

// ---------------------------------------------------------------------------------------------
// Small helpers.

std::string f2(Opt v, int d = 2) { return v ? fixed(v, d) : "–"; }
std::string pm(Opt mean, Opt sd, int d = 2) {
  if (!mean) return "–";
  return sd ? fmt::format("{:.{}f} ± {:.{}f}", *mean, d, *sd, d) : fixed(mean, d);
}
std::string diff(Opt ours, Opt thesis, int d = 2) {
  if (!ours || !thesis) return "–";
  return fmt::format("{:+.{}f}", *ours - *thesis, d);
}

Opt mean_of(const std::vector<double>& v) {
  return v.empty() ? Opt() : Opt(eval::table_summary(v).average);
}

// A Markdown/HTML document as a list of blocks, rendered twice.
struct Block {
  enum Kind { Heading, Text, Table, Image } kind = Text;
  int level = 2;
  std::string text;
  CsvTable table;
};

std::string md_cell(std::string s) {
  std::string o;
  for (const char c : s) o += c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

std::string render_markdown(const std::vector<Block>& doc) {
  std::string o;
  for (const auto& b : doc) {
    switch (b.kind) {
      case Block::Heading:
        o += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n";
        break;
      case Block::Text:
        o += b.text + "\n\n";
        break;
      case Block::Image:
        o += "![" + b.text + "](" + b.table.header.at(0) + ")\n\n";
        break;
      case Block::Table: {
        if (!b.text.empty()) o += b.text + "\n\n";
        o += "|";
        for (const auto& h : b.table.header) o += " " + md_cell(h) + " |";
        o += "\n|";
        for (std::size_t i = 0; i < b.table.header.size(); ++i) o += i < 1 ? " --- |" : " ---: |";
        o += "\n";
        for (const auto& r : b.table.rows) {
          o += "|";
          for (const auto& c : r) o += " " + md_cell(c) + " |";
          o += "\n";
        }
        o += "\n";
        break;
      }
    }
  }
  return o;
}

// Markdown's `code` and **bold** in our text blocks, as HTML.
std::string html_inline(const std::string& s) {
  std::string o, e = xml_escape(s);
  bool code = false, bold = false;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (e[i] == '`') {
      o += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && e.compare(i, 2, "**") == 0) {
      o += bold ? "</b>" : "<b>";
      bold = !bold;
      ++i;
    } else {
      o += e[i];
    }
  }
  return o;
}

std::string render_html(const std::vector<Block>& doc, const std::string& title) {
  std::string o =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + xml_escape(title) +
      "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;}"
      "table{border-collapse:collapse;margin:0 0 1.5em;}td,th{border:1px solid #bbb;padding:2px "
      "8px;text-align:right;}td:first-child,th:first-child{text-align:left;}"
      "tr.failed td{background:#fde0e0;}img{max-width:100%;}</style></head><body>\n";
  for (const auto& b : doc) {
    switch (b.kind) {
      case Block::Heading:
        o += fmt::format("<h{0}>{1}</h{0}>\n", b.level, html_inline(b.text));
        break;
      case Block::Text: {
        std::string t = b.text;
        if (t.rfind("- ", 0) == 0) {  // a list
          o += "<ul>";
          std::size_t start = 0;
          while (start < t.size()) {
            auto end = t.find('\n', start);
            if (end == std::string::npos) end = t.size();
            o += "<li>" + html_inline(t.substr(start + 2, end - start - 2)) + "</li>";
            start = end + 1;
          }
          o += "</ul>\n";
        } else {
          o += "<p>" + html_inline(t) + "</p>\n";
        }
        break;
      }
      case Block::Image:
        o += "<p><img src=\"" + xml_escape(b.table.header.at(0)) + "\" alt=\"" +
             xml_escape(b.text) + "\"></p>\n";
        break;
      case Block::Table: {
        if (!b.text.empty()) o += "<p>" + html_inline(b.text) + "</p>\n";
        o += "<table><tr>";
        for (const auto& h : b.table.header) o += "<th>" + xml_escape(h) + "</th>";
        o += "</tr>\n";
        for (const auto& r : b.table.rows) {
          const bool failed = std::find(r.begin(), r.end(), "FAILED") != r.end();
          o += failed ? "<tr class=\"failed\">" : "<tr>";
          for (const auto& c : r) o += "<td>" + xml_escape(c) + "</td>";
          o += "</tr>\n";
        }
        o += "</table>\n";
        break;
      }
    }
  }
  return o + "</body></html>\n";
}

// ---------------------------------------------------------------------------------------------
// The report itself.

struct Writer {
  const RunResults& run;
  fs::path out, tables, figures;
  fs::path ref_dir;
  ThesisSet set;
  std::vector<Block> doc;
  ReportOutcome outcome;

  void heading(const std::string& t, int level = 2) {
    doc.push_back({Block::Heading, level, t, {}});
  }
  void text(const std::string& t) { doc.push_back({Block::Text, 0, t, {}}); }
  void table(const std::string& caption, CsvTable t) {
    doc.push_back({Block::Table, 0, caption, std::move(t)});
  }
  void image(const std::string& alt, const std::string& path) {
    CsvTable t;
    t.header = {path};
    doc.push_back({Block::Image, 0, alt, t});
  }
  // A gnuplot figure: figures/<name>.png|svg|pdf (and its script), shown in the report.
  void figure(const std::string& name, const std::string& script, const std::string& caption,
              int width = 960, int height = 480) {
    if (!gnuplot_available()) {
      if (!gnuplot_missing_said) {
        text(
            "Figures skipped: `gnuplot` was not found (scripts/install-deps.sh installs "
            "Debian's gnuplot-nox).");
        gnuplot_missing_said = true;
      }
      return;
    }
    render_gnuplot(figures / name, script, width, height);
    outcome.figures += 3;
    text(fmt::format("{} (`figures/{}.svg`, `.pdf`, `.png`; the script `{}.gp`).", caption, name,
                     name));
    image(caption, "figures/" + name + ".png");
  }
  bool gnuplot_missing_said = false;
  void write_table(const std::string& name, const CsvTable& t) {
    write_csv(tables / (name + ".csv"), t);
    ++outcome.tables;
  }
  std::optional<ReferenceTable> reference(const std::string& id) const {
    try {
      return read_reference_table(ref_dir, id);
    } catch (const std::exception&) {
      return std::nullopt;  // the comparison column stays empty; our table is still written
    }
  }
  std::string site(const std::string& p) const {
    const ResultRow* r = run.patient_row(p);
    return r ? r->text("site") : "";
  }
  // A patient whose shared work failed (no pose columns): its status and message.
  std::pair<std::string, std::string> patient_status(const std::string& p) const {
    const ResultRow* r = run.patient_row(p);
    if (!r || r->text("footage_frames").empty())
      return {"failed", r ? r->text("message") : "no rows"};
    return {"ok", ""};
  }

  void poses();
  void segmentation();
  void registration_tables();
  void reference_notice();
  void extra_tables();
  void surface();
  void clinical();
  void color();
  // Per scenario x method: the cells measured (those with cols[0]) and each column's mean over
  // the patients' ok cells; no rows when no cell has cols[0].
  CsvTable averages(const std::vector<std::string>& cols) const;
  void failed_cells();
  void suspect_cells();
  void paired_headline();
  void convergence();
};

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

// "S1".."S4" -> 0..3; -1 for a scenario the thesis did not have.
int thesis_scenario(const std::string& s) {
  if (s.size() == 2 && s[0] == 'S' && s[1] >= '1' && s[1] <= '4') return s[1] - '1';
  return -1;
}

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
      for (const auto& p : run.patients) {
        const ResultRow* c = run.cell(p, sc, m);
        if (!c || c->text("status") != "ok") continue;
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
      for (const auto& p : run.patients) {
        const ResultRow* c = run.cell(p, sc, m);
        if (!c || c->text("status") != "ok") continue;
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

// The model's surface (schema 5, a sweep with `mesh: true`; docs/surface.md), beside the cloud's
// own distances.
void Writer::surface() {
  const CsvTable t = averages({"mesh_triangles", "mesh_area_mm2", "mesh_holes",
                               "mesh_hole_area_mm2", "mean_mesh_to_ref_footprint_mm",
                               "mean_model_to_ref_footprint_mm", "mean_ref_to_mesh_mm",
                               "mean_ref_to_model_mm", "mean_mesh_to_ref_mm", "time_mesh_ms"});
  if (t.rows.empty()) return;
  write_table("surface", t);
  heading("The model's surface");
  table(
      "The mesh made from each model (`tables/surface.csv`, averages over the patients; "
      "docs/surface.md): CGAL's advancing front on the model thinned to 3 mm voxels and "
      "jet-smoothed. Its holes are the boundary loops other than each part's outer edge (the "
      "openings between arm and torso among them). Mesh→reference is measured over the surface "
      "(inside the reference's footprint, then everywhere), beside the cloud's "
      "(`mean_model_to_ref_footprint_mm`); reference→mesh to its triangles, beside "
      "reference→model.",
      t);
}

// The clinical measures on the mesh (schema 6; docs/clinical.md), the treated breasts and
// patients apart: their medians over the breasts (volume, nipple) or the patients (asymmetry).
void Writer::clinical() {
  CsvTable t;
  t.header = {"scenario",
              "method",
              "breasts_untreated",
              "volume_error_untreated_median_abs_pct",
              "breasts_lumpectomy",
              "volume_error_lumpectomy_median_abs_pct",
              "breasts_mastectomy",
              "volume_error_mastectomy_median_abs_ml",
              "patients_untreated",
              "asymmetry_error_untreated_median_abs_pp",
              "patients_lumpectomy",
              "asymmetry_error_lumpectomy_median_abs_pp",
              "nipple_error_median_mm",
              "nipple_error_max_mm",
              "inter_nipple_error_median_abs_mm",
              "reference_volume_error_untreated_median_abs_pct",
              "time_clinical_ms"};
  const auto median = [](std::vector<double> v) -> Opt {
    if (v.empty()) return Opt();
    return eval::median(std::move(v));
  };
  const auto count = [](const std::vector<double>& v) { return std::to_string(v.size()); };
  for (const auto& sc : run.scenarios) {
    for (const auto& m : run.methods) {
      std::map<std::string, std::vector<double>> volume, asymmetry;
      std::vector<double> nipple, inter, reference, time;
      for (const auto& p : run.patients) {
        const ResultRow* c = run.cell(p, sc, m);
        if (!c || c->text("status") != "ok" || !c->number("breast_volume_left_ml")) continue;
        std::set<std::string> treatments;
        for (const std::string side : {"left", "right"}) {
          const std::string treatment = c->text("treatment_" + side);
          treatments.insert(treatment);
          if (treatment == "mastectomy") {
            if (const Opt e = c->number("breast_volume_error_" + side + "_ml"))
              volume[treatment].push_back(std::abs(*e));
            continue;
          }
          if (const Opt e = c->number("breast_volume_error_" + side + "_pct"))
            volume[treatment].push_back(std::abs(*e));
          if (const Opt e = c->number("nipple_error_" + side + "_mm")) nipple.push_back(*e);
          if (const Opt e = c->number("reference_breast_volume_error_" + side + "_pct");
              e && treatment == "none")
            reference.push_back(std::abs(*e));
        }
        const std::string patient = treatments.count("mastectomy")   ? "mastectomy"
                                    : treatments.count("lumpectomy") ? "lumpectomy"
                                                                     : "none";
        if (const Opt e = c->number("volume_asymmetry_error_pp"))
          asymmetry[patient].push_back(std::abs(*e));
        if (const Opt e = c->number("inter_nipple_error_mm")) inter.push_back(std::abs(*e));
        if (const Opt e = c->number("time_clinical_ms")) time.push_back(*e);
      }
      if (time.empty()) continue;
      const auto max_of = [](const std::vector<double>& v) {
        return v.empty() ? Opt() : Opt(*std::max_element(v.begin(), v.end()));
      };
      t.rows.push_back({sc, m, count(volume["none"]), fixed(median(volume["none"]), 1),
                        count(volume["lumpectomy"]), fixed(median(volume["lumpectomy"]), 1),
                        count(volume["mastectomy"]), fixed(median(volume["mastectomy"]), 1),
                        count(asymmetry["none"]), fixed(median(asymmetry["none"]), 1),
                        count(asymmetry["lumpectomy"]), fixed(median(asymmetry["lumpectomy"]), 1),
                        fixed(median(nipple), 1), fixed(max_of(nipple), 1), fixed(median(inter), 1),
                        fixed(median(reference), 1), fixed(mean_of(time), 0)});
    }
  }
  if (t.rows.empty()) return;
  write_table("clinical", t);
  heading("Clinical measures");
  table(
      "What a clinician measures on the mesh, against the truth in ground_truth/breasts.yaml "
      "(`tables/clinical.csv`; docs/clinical.md): each breast's volume over a chest wall "
      "interpolated per horizontal slice from the chest beside it, the nipple as the surface's "
      "sharpest peak, the volume asymmetry 100 (L − R) / mean. Treated breasts and patients are "
      "apart: a lumpectomy's volume loss, a mastectomy's hollow (its error in mL, its nipple and "
      "asymmetry left out). Medians of absolute errors over the breasts (volume, nipple) or the "
      "patients (asymmetry, inter-nipple); the reference scan's own volume error is what the "
      "measure costs before any reconstruction.",
      t);
}

// The model's colours against the reference's (a scenario with `color_transfer: true`;
// docs/color.md), before and after the HD photos' transfer.
void Writer::color() {
  const CsvTable t =
      averages({"color_de00_raw_mean", "color_de00_mean", "color_de00_raw_p95", "color_de00_p95",
                "color_seam_raw_de00", "color_seam_de00", "color_uncolored_pct", "time_color_ms"});
  if (t.rows.empty()) return;
  write_table("color", t);
  heading("Colour");
  table(
      "The model's colours against the reference's vertex colours (on the phantom the true "
      "albedo; `tables/color.csv`, averages over the patients; docs/color.md): CIEDE2000 at each "
      "model point's nearest reference vertex (mean, p95) and across the seams between the "
      "views, as the Kinect gave them (raw) and after the previous framework's colour transfer "
      "to the HD photos' statistics (thesis eq. 3.1) and the fill of the points no view coloured.",
      t);
}

void Writer::failed_cells() {
  CsvTable f;
  f.header = {"patient", "scenario", "method", "status", "message"};
  for (const auto& r : run.rows) {
    if (r.text("status") == "ok") continue;
    f.rows.push_back({r.text("patient"), r.text("scenario"), r.text("method"), r.text("status"),
                      r.text("message")});
  }
  outcome.failed_cells = static_cast<int>(f.rows.size());
  write_table("failed_cells", f);
  heading("Failed cells");
  if (f.rows.empty()) {
    text("None: every cell finished.");
    return;
  }
  // One line per patient and message, so a broken patient does not fill pages.
  CsvTable shown;
  shown.header = {"patient", "status", "cells", "message"};
  std::map<std::pair<std::string, std::string>, std::vector<std::string>> groups;
  std::vector<std::pair<std::string, std::string>> order;
  for (const auto& r : f.rows) {
    const auto key = std::make_pair(r[0], r[4]);
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(r[1] + "/" + r[2]);
  }
  for (const auto& key : order) {
    const auto& cells = groups[key];
    std::string list = cells.size() > 6 ? fmt::format("{} cells", cells.size()) : "";
    if (list.empty()) {
      for (const auto& c : cells) list += (list.empty() ? "" : ", ") + c;
    }
    shown.rows.push_back({key.first, "FAILED", list, key.second});
  }
  table(fmt::format("**{} of {} cells failed** (`tables/failed_cells.csv`); their metrics are "
                    "left out of every table and marked in the per-patient tables.",
                    f.rows.size(), run.rows.size()),
        shown);
}

namespace {

// Whether a row's verdict concerns one lateral view: a reason naming that side, or one about the
// whole cell (the two turn axes).
bool view_flagged(const ResultRow& r, const std::string& side) {
  if (r.text("suspect") != "true") return false;
  const std::string& reasons = r.text("suspect_reasons");
  std::size_t start = 0;
  while (start < reasons.size()) {
    std::size_t end = reasons.find("; ", start);
    if (end == std::string::npos) end = reasons.size();
    const std::string one = reasons.substr(start, end - start);
    const bool names_left = one.rfind("left:", 0) == 0, names_right = one.rfind("right:", 0) == 0;
    if ((!names_left && !names_right) || one.rfind(side + ":", 0) == 0) return true;
    start = end + 2;
  }
  return false;
}

}  // namespace

void Writer::suspect_cells() {
  CsvTable t;
  t.header = {"patient", "scenario", "method", "suspect_reasons"};
  std::size_t judged = 0;
  for (const auto& r : run.rows) {
    if (r.text("status") != "ok" || r.text("suspect").empty()) continue;
    ++judged;
    if (r.text("suspect") == "true")
      t.rows.push_back(
          {r.text("patient"), r.text("scenario"), r.text("method"), r.text("suspect_reasons")});
  }
  outcome.suspect_cells = static_cast<int>(t.rows.size());
  write_table("suspect_cells", t);
  heading("Suspect cells");
  if (judged == 0) {
    text("No verdicts: this run's results.csv predates the quality flags (schema 8).");
    return;
  }
  text(fmt::format(
      "**{} of {} finished cells are suspect** (`tables/suspect_cells.csv`): a number of theirs "
      "may be wrong, and the reasons say where to look. The flags need no ground truth "
      "(docs/quality.md): a lateral turn outside the poses' interval or about a tilted axis, "
      "the two views turning about different axes, a method far from what the others agree "
      "on, a method that gave up. Their numbers stay in the "
      "tables below.",
      t.rows.size(), judged));
  // Against the truth, when the dataset has it: the flags as a detector of wrong views.
  std::size_t bad = 0, bad_flagged = 0, good = 0, good_flagged = 0;
  for (const auto& r : run.rows) {
    if (r.text("status") != "ok" || r.text("suspect").empty()) continue;
    for (const std::string side : {"left", "right"}) {
      const Opt e = r.number("rotation_error_" + side + "_deg");
      const Opt d = r.number("translation_error_" + side + "_mm");
      if (!e || !d) continue;
      const bool flagged = view_flagged(r, side);
      if (*e > 5.0 || *d > 20.0) {
        ++bad;
        bad_flagged += flagged ? 1 : 0;
      } else if (*e <= 2.0 && *d <= 10.0) {
        ++good;
        good_flagged += flagged ? 1 : 0;
      }
    }
  }
  if (bad + good > 0) {
    text(fmt::format(
        "With this dataset's truth, the flags as a detector: {} of {} lateral views beyond "
        "5° or 20 mm are flagged (recall {}), and {} of {} views within 2° and 10 mm "
        "(false alarms {}).",
        bad_flagged, bad, bad > 0 ? fixed(100.0 * bad_flagged / bad, 1) + " %" : "–", good_flagged,
        good, good > 0 ? fixed(100.0 * good_flagged / good, 1) + " %" : "–"));
  }
  if (t.rows.empty()) return;
  CsvTable shown = t;
  if (shown.rows.size() > 40) {
    shown.rows.resize(40);
    text(fmt::format("The first 40 of {}, in sweep order:", t.rows.size()));
  }
  table("", shown);
}

void Writer::paired_headline() {
  const std::string metric = "mean_ref_to_model_mm";
  if (run.methods.size() < 2) return;
  CompareOptions o;
  o.metrics = {metric};
  const CompareOutcome c = compare_results(run, nullptr, o);
  const std::string& base = run.methods.front();
  CsvTable t;
  t.header = {"scenario",
              "method",
              "cells",
              "mean",
              "median",
              "p25–p75",
              "min–max",
              "Δ median vs " + base,
              "Δ mean [95 % interval]",
              "W/T/L",
              "p (Holm)",
              "verdict"};
  for (const auto& sc : run.scenarios) {
    for (const auto& m : run.methods) {
      std::vector<double> v;
      for (const auto& p : run.patients) {
        const ResultRow* cell = run.cell(p, sc, m);
        if (cell && cell->text("status") == "ok") {
          if (const Opt d = cell->number(metric)) v.push_back(*d);
        }
      }
      CsvRow row = {sc, m, std::to_string(v.size())};
      if (v.empty()) {
        row.insert(row.end(), 9, "–");
      } else {
        std::sort(v.begin(), v.end());
        const auto q = [&](double x) { return eval::percentile_sorted(v, x); };
        row.push_back(f2(mean_of(v)));
        row.push_back(f2(q(50)));
        row.push_back(f2(q(25)) + "–" + f2(q(75)));
        row.push_back(f2(v.front()) + "–" + f2(v.back()));
        const CompareRow* r = nullptr;
        for (const auto& x : c.rows) {
          if (x.scenario == sc && x.method == m) r = &x;
        }
        if (m == base || !r || r->pairs == 0) {
          row.insert(row.end(), 5, m == base ? "(baseline)" : "–");
        } else {
          row.push_back(fmt::format("{:+.3f}", r->diff_median.value_or(0.0)));
          row.push_back(fmt::format("{:+.3f} [{:+.3f}, {:+.3f}]", r->diff_mean.value_or(0.0),
                                    r->diff_mean_low.value_or(0.0),
                                    r->diff_mean_high.value_or(0.0)));
          row.push_back(fmt::format("{}/{}/{}", r->wins, r->ties, r->losses));
          row.push_back(fmt::format("{:.3f}", r->p_holm));
          row.push_back(r->verdict);
        }
      }
      t.rows.push_back(std::move(row));
    }
  }
  write_table("headline_paired", t);
  table(fmt::format(
            "Spread and the paired comparison behind every headline mean (mm, reference→model; "
            "`tables/headline_paired.csv`). Δ is the method minus {0} on the same patient: its "
            "median, its mean with a seeded bootstrap 95 % interval, and wins / ties / losses "
            "for the method (ties within 0.01 mm); p is Wilcoxon's signed-rank test, "
            "Holm-adjusted over each scenario's methods. A mean that differs while the "
            "interval holds 0 or the losses outnumber the wins is one patient's doing, not the "
            "method's. `torsobench compare` gives the same for every metric (docs/compare.md).",
            base),
        t);
  for (const FriedmanRow& f : c.friedman) {
    const std::string name = "cd_" + f.scenario;
    write_cd_diagram(figures / (name + ".svg"), f);
    ++outcome.figures;
    image(f.scenario + ": critical-difference diagram", "figures/" + name + ".svg");
  }
  if (!c.friedman.empty()) {
    text(
        "Critical-difference diagrams (Demšar 2006) of the same distance: the methods' average "
        "ranks over the patients (1 = best) and Friedman's p; methods joined by a bar are within "
        "Nemenyi's critical difference of each other (`figures/cd_<scenario>.svg`).");
  }
}

void Writer::convergence() {
  CsvTable t;
  t.header = {"scenario",           "method",         "registrations",
              "iterations_median",  "iterations_p90", "iterations_max",
              "iteration_cap_hits", "converged",      "reasons"};
  for (const auto& sc : run.scenarios) {
    for (const auto& m : run.methods) {
      std::vector<double> it;
      int cap = 0, converged = 0;
      std::map<std::string, int> reasons;
      for (const auto& p : run.patients) {
        const ResultRow* c = run.cell(p, sc, m);
        if (!c || c->text("status") != "ok") continue;
        for (const char* side : {"left", "right"}) {
          const std::string s = side;
          const Opt n = c->number("iterations_" + s);
          if (!n) continue;
          it.push_back(*n);
          cap += c->text("iteration_cap_hit_" + s) == "true";
          converged += c->text("converged_" + s) == "true";
          const std::string& reason = c->text("reason_" + s);
          ++reasons[reason.empty() ? "?" : reason];
        }
      }
      std::string why;
      for (const auto& [r, k] : reasons)
        why += fmt::format("{}{} {}", why.empty() ? "" : ", ", r, k);
      std::sort(it.begin(), it.end());
      const auto q = [&](double x) {
        return it.empty() ? Opt() : Opt(eval::percentile_sorted(it, x));
      };
      t.rows.push_back({sc, m, std::to_string(it.size()), f2(q(50), 0), f2(q(90), 0),
                        f2(it.empty() ? Opt() : Opt(it.back()), 0), std::to_string(cap),
                        std::to_string(converged), why});
    }
  }
  write_table("convergence", t);
  heading("Convergence");
  table(
      "Fine registration's iterations per lateral view (two per finished cell), how many "
      "stopped at the profile's iteration cap, how many PCL reports converged, and the stop "
      "reasons (`transform`: the step fell below the transformation epsilon; `iterations`: the "
      "cap; `time_cap`: the wall-clock cap). `tables/convergence.csv`.",
      t);
  // The iteration histogram per method (all scenarios), and each cell's error against its time.
  double most = 1.0;
  std::map<std::string, std::vector<double>> iterations;
  std::map<std::string, std::vector<std::pair<double, double>>> error_time;
  for (const auto& r : run.rows) {
    if (r.text("status") != "ok") continue;
    const std::string& m = r.text("method");
    Opt worst;
    for (const char* side : {"left", "right"}) {
      const std::string sd = side;
      if (const Opt n = r.number("iterations_" + sd)) {
        iterations[m].push_back(*n);
        most = std::max(most, *n);
      }
      if (const Opt e = r.number("rotation_error_" + sd + "_deg"))
        worst = std::max(worst.value_or(0.0), *e);
    }
    const Opt ms = r.number("time_registration_ms");
    if (worst && ms && *ms > 0.0) error_time[m].push_back({*ms / 1000.0, std::max(*worst, 1e-3)});
  }
  const double bin = std::max(1.0, std::ceil(most / 20.0));
  std::string hist, hplot, scatter, splot;
  int block = 0;
  for (const auto& m : run.methods) {
    const auto& it = iterations[m];
    if (!it.empty()) {
      std::vector<int> counts(static_cast<std::size_t>(std::floor(most / bin)) + 1, 0);
      for (const double n : it) ++counts[static_cast<std::size_t>(std::floor(n / bin))];
      hist += fmt::format("$h{} << EOD\n", block);
      for (std::size_t i = 0; i < counts.size(); ++i)
        hist += fmt::format("{:.6g} {}\n", (static_cast<double>(i) + 0.5) * bin, counts[i]);
      hist += "EOD\n";
      hplot += fmt::format("{}$h{} using 1:2 with histeps lw 2 title \"{}\"",
                           hplot.empty() ? "plot " : ", \\\n     ", block, gnuplot_quote(m));
    }
    const auto& et = error_time[m];
    if (!et.empty()) {
      scatter += fmt::format("$s{} << EOD\n", block);
      for (const auto& [sec, deg] : et) scatter += fmt::format("{:.6g} {:.6g}\n", sec, deg);
      scatter += "EOD\n";
      splot += fmt::format("{}$s{} using 1:2 with points pt {} ps 1 title \"{}\"",
                           splot.empty() ? "plot " : ", \\\n     ", block, 5 + 2 * block,
                           gnuplot_quote(m));
    }
    ++block;
  }
  if (!hplot.empty()) {
    figure("convergence_iterations",
           hist +
               fmt::format("set title \"Fine-registration iterations per lateral view\"\n"
                           "set xlabel \"iterations (bins of {:g})\"\nset ylabel \"views\"\n"
                           "set grid ytics lc rgb \"#dddddd\"\nset key top center\n"
                           "set xrange [0:{:g}]\nset yrange [0:*]\n",
                           bin, (std::floor(most / bin) + 1) * bin) +
               hplot + "\n",
           "Iterations of every fine registration, per method (a peak at the right end is the "
           "iteration cap)",
           900, 420);
  }
  if (!splot.empty()) {
    figure("error_vs_time",
           scatter +
               "set title \"Worse lateral rotation error against registration time, per cell\"\n"
               "set xlabel \"registration time (s)\"\nset ylabel \"rotation error (deg)\"\n"
               "set logscale xy\nset format x \"%g\"\nset format y \"%g\"\n"
               "set grid xtics ytics lc rgb \"#dddddd\"\nset key outside right\n" +
               splot + "\n",
           "Each cell's worse lateral rotation error against its registration time (both "
           "logarithmic): lower left is better and faster",
           900, 460);
  }
}

CsvTable headline(const RunResults& run, const fs::path& ref_dir) {
  CsvTable t;
  t.header = {"mean ref→model (mm)"};
  t.header.insert(t.header.end(), run.methods.begin(), run.methods.end());
  for (const auto& sc : run.scenarios) {
    CsvRow row = {sc};
    const int k = thesis_scenario(sc);
    std::optional<ReferenceTable> ref;
    if (k >= 0) {
      try {
        ref = read_reference_table(ref_dir, fmt::format("B_{}", 13 + k));
      } catch (const std::exception&) {
      }
    }
    for (const auto& m : run.methods) {
      std::vector<double> v;
      for (const auto& p : run.patients) {
        const ResultRow* c = run.cell(p, sc, m);
        if (c && c->text("status") == "ok") {
          if (const Opt d = c->number("mean_ref_to_model_mm")) v.push_back(*d);
        }
      }
      const Opt thesis = ref ? ref->number("Average", ref->column(m)) : Opt();
      row.push_back(f2(mean_of(v)) + (thesis ? " (" + f2(thesis) + ")" : ""));
    }
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace

ReportOutcome write_report(const ReportOptions& options) {
  const RunResults run = load_run_results(options.run);
  if (run.rows.empty()) {
    throw std::runtime_error((options.run / "results.csv").string() + ": no rows to report");
  }
  Writer w{run, options.out.empty() ? options.run : options.out, {}, {}, {}, ThesisSet::Main, {},
           {}};
  w.tables = w.out / "tables";
  w.figures = w.out / "figures";
  fs::create_directories(w.tables);
  fs::create_directories(w.figures);
  w.ref_dir = options.reference_dir.empty() ? default_reference_dir() : options.reference_dir;
  const std::string dataset_name =
      run.manifest.count("dataset_name") ? run.manifest.at("dataset_name") : "";
  if (options.set == "independent" ||
      (options.set == "auto" && dataset_name.find("independent") != std::string::npos)) {
    w.set = ThesisSet::Independent;
  } else if (options.set != "main" && options.set != "auto") {
    throw std::invalid_argument("--set " + options.set + ": expected auto, main or independent");
  }
  const auto get = [&](const char* k) {
    return run.manifest.count(k) ? run.manifest.at(k) : std::string("?");
  };
  const std::string title = "torsobench report: " + get("sweep") + " on " + dataset_name;
  w.heading(title, 1);
  w.text(fmt::format(
      "- run folder: `{}`\n- sweep: `{}` ({}), configuration hash `{}`\n- dataset: `{}` ({} "
      "patients)\n- torsobench revision: `{}`\n- cells: {} ({} scenarios × {} methods × {} "
      "patients)\n- compared with the thesis's {} tables (`reports/thesis_reference/`)",
      options.run.string(), get("sweep"), get("sweep_file"), get("config_hash"), get("dataset"),
      run.patients.size(), get("git_revision"), run.rows.size(), run.scenarios.size(),
      run.methods.size(), run.patients.size(),
      w.set == ThesisSet::Independent ? "independent-set" : "main-set"));
  w.text(
      "Δ is ours minus the thesis's. The thesis measured real patients; a synthetic dataset "
      "is not those patients, so the differences say how our data and pipeline compare with "
      "its recordings, not whether either is right.");
  w.suspect_cells();  // first: what of the rest may be wrong
  const CsvTable head = headline(run, w.ref_dir);
  w.heading("Headline");
  w.table(
      "Mean distance from the reference to the model (mm), average over the patients' "
      "finished cells; the thesis's in brackets (tables B.13–B.16).",
      head);
  w.paired_headline();
  std::vector<std::string> profiles;
  for (const auto& r : run.rows) {
    const std::string& pr = r.text("profile");
    if (!pr.empty() && std::find(profiles.begin(), profiles.end(), pr) == profiles.end())
      profiles.push_back(pr);
  }
  std::string profile_list;
  for (const auto& pr : profiles) profile_list += (profile_list.empty() ? "`" : ", `") + pr + "`";
  w.text(fmt::format(
      "**What ran.** Registration profile {}. The `default` profile is bounded: an iteration "
      "cap, a wall-clock cap per registration and a subsampled source (below, from this "
      "build's method registry; a sweep's `params:` may have changed them: see its file; the "
      "Convergence section shows how often the caps stopped a run). The thesis's times are "
      "for its own, unbounded stop criteria (the `thesis` profile), so the time tables "
      "compare different stop rules as much as different code.",
      profile_list.empty() ? "not recorded" : profile_list));
  CsvTable caps;
  caps.header = {"method",     "profile",       "max_iterations",
                 "time_cap_s", "source_stride", "max_correspondence_mm"};
  for (const auto& pr : profiles) {
    for (const auto& m : run.methods) {
      CsvRow row = {m, pr};
      const reg::MethodInfo* info = nullptr;
      for (const auto& i : reg::registered_methods()) {
        if (i.name == m) info = &i;
      }
      for (const char* name :
           {"max_iterations", "time_cap_s", "source_stride", "max_correspondence_mm"}) {
        std::string cell = "–";
        for (const auto& spec : info ? info->params : std::vector<reg::ParamSpec>{}) {
          if (spec.name != name) continue;
          const double v = pr == "thesis" ? spec.thesis_value : spec.default_value;
          cell = v >= 1e99 ? "unlimited" : io::shortest(v);
        }
        row.push_back(cell);
      }
      caps.rows.push_back(std::move(row));
    }
  }
  if (!caps.rows.empty()) w.table("The profile's caps per method (`torsobench methods`).", caps);
  w.text(
      "**What the distances measure.** Reference→model (the headline) asks how far each point "
      "of the reference scan is from the model: registration error and holes. Model→reference "
      "and the Hausdorff distance also count the model's points outside the reference scan's "
      "footprint (arms, abdomen, neck: parts the reference does not cover), so they measure "
      "coverage as much as registration and can be tens of millimetres when the registration "
      "is right.");
  w.failed_cells();
  w.poses();
  w.segmentation();
  w.registration_tables();
  w.extra_tables();
  w.surface();
  w.clinical();
  w.color();
  w.convergence();
  w.outcome.headline = render_markdown({Block{Block::Table, 0, "", head}});
  w.outcome.markdown = w.out / "report.md";
  w.outcome.html = w.out / "report.html";
  for (const auto& [file, text] :
       {std::pair<fs::path, std::string>{w.outcome.markdown, render_markdown(w.doc)},
        {w.outcome.html, render_html(w.doc, title)}}) {
    std::ofstream o(file, std::ios::binary | std::ios::trunc);
    o << text;
    if (!o) throw std::runtime_error(file.string() + ": cannot write the report");
  }
  return w.outcome;
}

}  // namespace tb::reports
