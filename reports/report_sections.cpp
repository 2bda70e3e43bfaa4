// The report's sections beyond the thesis: surface, clinical, colour, failed and suspect cells,
// the paired headline and convergence.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "eval/paired_stats.hpp"
#include "eval/pose_hits.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/registration/method.hpp"
#include "reports/compare.hpp"
#include "reports/consensus.hpp"
#include "reports/plot.hpp"
#include "reports/pose_summary.hpp"
#include "reports/report_writer.hpp"

namespace tb::reports::report_detail {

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
      for (const ResultRow* c : run.ok_cells(sc, m)) {
        if (!c->number("breast_volume_left_ml")) continue;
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
  for (const std::string& one : split_reasons(r.text("suspect_reasons"))) {
    const bool names_left = one.rfind("left:", 0) == 0, names_right = one.rfind("right:", 0) == 0;
    if ((!names_left && !names_right) || one.rfind(side + ":", 0) == 0) return true;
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
      std::vector<double> v = run.ok_values(sc, m, metric);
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
      for (const ResultRow* c : run.ok_cells(sc, m)) {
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

// Bland-Altman agreement of the model's breast volumes with the truth, per scenario and method,
// over the breasts that are not mastectomies (a mastectomy's truth is a hollow of a few mL): what
// the clinical literature reports against MRI or a reference scanner, where a median hides the
// spread (docs/clinical.md).
void Writer::agreement() {
  CsvTable t;
  t.header = {"scenario", "method", "breasts", "bias_ml", "sd_ml", "loa_lower_ml", "loa_upper_ml"};
  std::string data, plot;
  int block = 0;
  for (const auto& sc : run.scenarios) {
    for (const auto& m : run.methods) {
      std::vector<double> model, truth;
      for (const ResultRow* c : run.ok_cells(sc, m)) {
        for (const std::string side : {"left", "right"}) {
          const Opt v = c->number("breast_volume_" + side + "_ml");
          const Opt e = c->number("breast_volume_error_" + side + "_ml");
          if (!v || !e || c->text("treatment_" + side) == "mastectomy") continue;
          model.push_back(*v);
          truth.push_back(*v - *e);
        }
      }
      const std::optional<eval::BlandAltman> ba = eval::bland_altman(model, truth);
      if (!ba) continue;
      t.rows.push_back({sc, m, std::to_string(ba->n), fixed(ba->bias, 1), fixed(ba->sd, 1),
                        fixed(ba->lower, 1), fixed(ba->upper, 1)});
      data += fmt::format("$b{} << EOD\n", block);
      for (std::size_t i = 0; i < ba->n; ++i)
        data += fmt::format("{:.6g} {:.6g}\n", ba->means[i], ba->differences[i]);
      data += "EOD\n";
      plot += fmt::format("{}$b{} using 1:2 with points pt 7 ps 0.8 title \"{} {}\"",
                          plot.empty() ? "plot " : ", \\\n     ", block, gnuplot_quote(sc),
                          gnuplot_quote(m));
      ++block;
    }
  }
  if (t.rows.empty()) return;
  write_table("bland_altman", t);
  table(
      "Agreement of the model's breast volumes with the truth (Bland and Altman; "
      "`tables/bland_altman.csv`): per scenario and method, over the breasts that are not "
      "mastectomies, the bias (mean of model − truth), the standard deviation of the differences "
      "and the 95 % limits of agreement, bias ± 1.96 SD, in mL.",
      t);
  figure("bland_altman",
         data +
             "set title \"Breast volume: model − truth against their mean\"\n"
             "set xlabel \"mean of model and truth (mL)\"\nset ylabel \"model − truth (mL)\"\n"
             "set grid xtics ytics lc rgb \"#dddddd\"\nset key outside right\n"
             "set xzeroaxis lt -1\n" +
             plot + "\n",
         "Each breast's volume difference against its mean, per scenario and method (the "
         "Bland-Altman plot; the limits are in the table above)",
         960, 480);
}

// The repeatability of the model's breast volumes within each breast, over the cells that
// measured it: across every scenario and method, across the scenarios of each method, and across
// the methods of each scenario (SEM, SEM %, smallest detectable change).
void Writer::repeatability() {
  const auto groups = [&](const std::vector<std::string>& scenarios,
                          const std::vector<std::string>& methods) {
    std::vector<std::vector<double>> breasts;
    for (const auto& p : run.patients) {
      for (const std::string side : {"left", "right"}) {
        std::vector<double> g;
        for (const auto& sc : scenarios) {
          for (const auto& m : methods) {
            const ResultRow* c = run.cell(p, sc, m);
            if (!c || c->text("status") != "ok" || c->text("treatment_" + side) == "mastectomy")
              continue;
            if (const Opt v = c->number("breast_volume_" + side + "_ml")) g.push_back(*v);
          }
        }
        breasts.push_back(std::move(g));
      }
    }
    return breasts;
  };
  CsvTable t;
  t.header = {"over", "breasts", "values", "sem_ml", "sem_pct", "sdc_ml"};
  const auto add = [&](const std::string& over, const std::vector<std::vector<double>>& g) {
    if (const auto r = eval::repeatability(g))
      t.rows.push_back({over, std::to_string(r->subjects), std::to_string(r->values),
                        fixed(r->sem, 1), fixed(r->sem_pct, 1), fixed(r->sdc, 1)});
  };
  add("every scenario and method", groups(run.scenarios, run.methods));
  for (const auto& m : run.methods) add(m + " across the scenarios", groups(run.scenarios, {m}));
  for (const auto& sc : run.scenarios) add(sc + " across the methods", groups({sc}, run.methods));
  if (t.rows.empty()) return;
  write_table("volume_repeatability", t);
  table(
      "Repeatability of the breast volumes within each breast (`tables/volume_repeatability.csv`): "
      "the standard error of measurement (the pooled within-breast SD of the model's volumes over "
      "the cells named), as a share of the mean volume, and the smallest detectable change, "
      "1.96 √2 SEM: a change between two reconstructions larger than it is real at 95 %.",
      t);
}

}  // namespace tb::reports::report_detail
