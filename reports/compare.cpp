#include "reports/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>

#include "eval/paired_stats.hpp"
#include "eval/summary.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "reports/csv.hpp"
#include "reports/plot.hpp"
#include "reports/results.hpp"

namespace tb::reports {
namespace fs = std::filesystem;
using Opt = std::optional<double>;

namespace {

bool contains(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }
bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string run_label(const fs::path& dir) {
  const fs::path p = dir.lexically_normal();
  const std::string name = (p.has_filename() ? p : p.parent_path()).filename().string();
  return name.empty() ? dir.string() : name;
}

// A cell's value of `metric` when the cell finished.
Opt value_of(const ResultRow* cell, const std::string& metric) {
  if (!cell || cell->text("status") != "ok") return std::nullopt;
  return cell->number(metric);
}

// One comparison's pairs: (method value, baseline value).
using Pairs = std::vector<std::pair<double, double>>;

CompareRow compare_pairs(const Pairs& pairs, const std::string& metric, double tie_tolerance,
                         const CompareOptions& o) {
  CompareRow r;
  r.metric = metric;
  r.lower_is_better = lower_is_better(metric);
  r.tie_tolerance = tie_tolerance;
  r.pairs = pairs.size();
  if (pairs.empty()) {
    r.verdict = "no pairs";
    return r;
  }
  std::vector<double> d, a, b;
  for (const auto& [m, base] : pairs) {
    d.push_back(m - base);
    a.push_back(m);
    b.push_back(base);
    const double better = r.lower_is_better ? base - m : m - base;
    if (better > tie_tolerance) {
      ++r.wins;
    } else if (better < -tie_tolerance) {
      ++r.losses;
    } else {
      ++r.ties;
    }
  }
  r.method_mean = eval::mean(a);
  r.baseline_mean = eval::mean(b);
  r.diff_mean = eval::mean(d);
  r.diff_median = eval::median(d);
  if (const auto iv =
          eval::bootstrap_interval(d, eval::Statistic::Mean, o.level, o.resamples, o.seed)) {
    r.diff_mean_low = iv->low;
    r.diff_mean_high = iv->high;
  }
  if (const auto iv =
          eval::bootstrap_interval(d, eval::Statistic::Median, o.level, o.resamples, o.seed)) {
    r.diff_median_low = iv->low;
    r.diff_median_high = iv->high;
  }
  const eval::SignedRankTest t = eval::wilcoxon_signed_rank(d, tie_tolerance);
  r.w_plus = t.w_plus;
  r.w_minus = t.w_minus;
  r.p_value = t.p_value;
  return r;
}

void set_verdicts(std::vector<CompareRow>& family, double alpha) {
  std::vector<double> p;
  for (const auto& r : family) p.push_back(r.p_value);
  const std::vector<double> adjusted = eval::holm_adjust(p);
  for (std::size_t i = 0; i < family.size(); ++i) {
    CompareRow& r = family[i];
    r.p_holm = adjusted[i];
    if (r.pairs == 0) continue;
    if (r.wins == 0 && r.losses == 0) {
      r.verdict = "tie";
    } else if (r.p_holm < alpha) {
      // W+ sums the ranks of the pairs where the method's value is the larger.
      const bool method_larger = r.w_plus > r.w_minus;
      r.verdict = method_larger == r.lower_is_better ? "worse" : "better";
    } else {
      r.verdict = "no difference";
    }
  }
}

std::string g(Opt v, int decimals = 3) { return v ? fmt::format("{:.{}f}", *v, decimals) : "–"; }
// The CD diagram's maximal groups, as first and last positions in `order` (ranks ascending): from
// each method, the furthest one within the CD, unless an earlier group already reaches as far.
std::vector<std::pair<std::size_t, std::size_t>> cd_groups(const std::vector<double>& ranks,
                                                           const std::vector<std::size_t>& order,
                                                           double cd) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t reach = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    std::size_t j = i;
    while (j + 1 < order.size() && ranks[order[j + 1]] - ranks[order[i]] <= cd) ++j;
    if (j > i && (i == 0 || j > reach)) out.emplace_back(i, j);
    reach = std::max(reach, j);
  }
  return out;
}

// Characters, not bytes: the titles hold a '·'.
double utf8_length(const std::string& text) {
  double n = 0;
  for (const unsigned char c : text) n += (c & 0xC0) != 0x80 ? 1 : 0;
  return n;
}
std::string p_text(double p) {
  return p < 1e-4 ? fmt::format("{:.1e}", p) : fmt::format("{:.4f}", p);
}

// The diagram's texts and widths. Text widths at 0.6 em a character (generous for a sans-serif
// face): the margins hold the longest label of each side and the figure the longer title line,
// so no viewer clips them.
struct CdLayout {
  std::vector<std::size_t> order;   // methods by average rank, best first
  std::vector<std::string> labels;  // in that order
  std::string title, subtitle;
  double left = 0.0, right = 0.0, width = 0.0;  // the axis's ends and the figure's width (px)
};
CdLayout cd_layout(const FriedmanRow& f) {
  CdLayout L;
  const std::size_t k = f.methods.size();
  L.order.resize(k);
  for (std::size_t i = 0; i < k; ++i) L.order[i] = i;
  std::sort(L.order.begin(), L.order.end(),
            [&](std::size_t a, std::size_t b) { return f.average_ranks[a] < f.average_ranks[b]; });
  const auto text_px = [](const std::string& text, double font_px) {
    return 0.6 * font_px * utf8_length(text);
  };
  double left_label = 0.0, right_label = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    L.labels.push_back(
        fmt::format("{} ({:.2f})", f.methods[L.order[i]], f.average_ranks[L.order[i]]));
    double& side = i < (k + 1) / 2 ? left_label : right_label;
    side = std::max(side, text_px(L.labels.back(), 13.0));
  }
  L.title = fmt::format("{} · {}", f.scenario, f.metric);
  L.subtitle = fmt::format("average ranks over {} {} (1 = best); Friedman p = {}", f.blocks,
                           f.scenario == "all" ? "blocks" : "patients", p_text(f.p_value));
  L.left = std::max(120.0, 20.0 + left_label + 14.0);
  L.right = L.left + 400.0;
  L.width = std::max({L.right + 14.0 + right_label + 20.0, 40.0 + text_px(L.title, 14.0),
                      40.0 + text_px(L.subtitle, 12.0)});
  return L;
}

}  // namespace

void write_cd_diagram(const fs::path& file, const FriedmanRow& f) {
  const std::size_t k = f.methods.size();
  const CdLayout L = cd_layout(f);
  const std::vector<std::size_t>& order = L.order;
  const std::size_t half = (k + 1) / 2;
  const double left = L.left, right = L.right, width = L.width, axis_y = 86, row_h = 22;
  const double top = axis_y + 28;
  const auto x_of = [&](double rank) {
    return left +
           (rank - 1.0) / std::max<double>(1.0, static_cast<double>(k) - 1.0) * (right - left);
  };
  const double height = top + row_h * static_cast<double>(half) + 50;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
      "font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n",
      width, height);
  s += fmt::format(
      "<text x=\"20\" y=\"16\" font-size=\"14\">{}</text>\n<text x=\"20\" y=\"33\" "
      "font-size=\"12\">{}</text>\n",
      xml_escape(L.title), xml_escape(L.subtitle));
  s += fmt::format(
      "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" "
      "stroke=\"black\"/>\n",
      left, axis_y, right, axis_y);
  for (std::size_t r = 1; r <= k; ++r) {
    const double x = x_of(static_cast<double>(r));
    s += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" "
        "stroke=\"black\"/><text x=\"{0:.1f}\" y=\"{3:.1f}\" "
        "text-anchor=\"middle\">{4}</text>\n",
        x, axis_y - 6, axis_y, axis_y - 10, r);
  }
  if (f.critical_difference) {
    const double x0 = left, x1 = std::min(x_of(1.0 + *f.critical_difference), width - 80);
    s += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"52\" x2=\"{:.1f}\" y2=\"52\" stroke=\"#c03030\" "
        "stroke-width=\"2\"/><text x=\"{:.1f}\" y=\"56\" fill=\"#c03030\">CD "
        "{:.2f}</text>\n",
        x0, x1, x1 + 6, *f.critical_difference);
  }
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t m = order[i];
    const double x = x_of(f.average_ranks[m]);
    const bool on_left = i < half;
    const double y = top + row_h * static_cast<double>(on_left ? i : k - 1 - i) + 10;
    const double end = on_left ? left - 10 : right + 10;
    s += fmt::format(
        "<polyline points=\"{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}\" "
        "fill=\"none\" stroke=\"#333\"/>\n",
        x, axis_y, x, y, end, y);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"{}\">{}</text>\n",
                     on_left ? end - 4 : end + 4, y + 4, on_left ? "end" : "start",
                     xml_escape(L.labels[i]));
  }
  if (f.critical_difference) {
    std::size_t bar = 0;
    for (const auto& [i, j] : cd_groups(f.average_ranks, order, *f.critical_difference)) {
      const double y = axis_y + 8 + 5 * static_cast<double>(bar++);
      s += fmt::format(
          "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" "
          "stroke=\"black\" stroke-width=\"3\"/>\n",
          x_of(f.average_ranks[order[i]]) - 3, y, x_of(f.average_ranks[order[j]]) + 3, y);
    }
  }
  s += "</svg>\n";
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << s;
  if (!out) throw std::runtime_error(file.string() + ": cannot write the figure");
}

namespace {

std::string file_safe(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

}  // namespace

bool lower_is_better(const std::string& column) {
  for (const char* higher : {"jaccard", "dice", "pose_hit", "model_points", "precision", "recall",
                             "fscore", "coverage", "keypoints"}) {
    if (contains(column, higher)) return false;
  }
  return true;
}

double default_tie_tolerance(const std::string& column) {
  if (contains(column, "jaccard") || contains(column, "dice")) return 1e-3;
  if (is_timing_column(column)) return 1.0;
  for (const char* unit : {"_mm", "_deg", "_pct"}) {
    if (ends_with(column, unit)) return 0.01;
  }
  return 1e-9;
}

const std::vector<std::string>& default_compare_metrics() {
  static const std::vector<std::string> m = {"mean_ref_to_model_mm",
                                             "mean_model_to_ref_footprint_mm",
                                             "fscore_5mm_pct",
                                             "rotation_error_left_deg",
                                             "rotation_error_right_deg",
                                             "translation_error_left_mm",
                                             "translation_error_right_mm",
                                             "time_registration_ms"};
  return m;
}

CompareOutcome compare_results(const RunResults& a, const RunResults* b, const CompareOptions& o) {
  if (o.by != "scenario" && o.by != "all") {
    throw std::invalid_argument("--by " + o.by + ": expected scenario or all");
  }
  if (!(o.alpha > 0.0 && o.alpha < 1.0)) throw std::invalid_argument("--alpha must be in (0, 1)");
  const std::vector<std::string> metrics =
      o.metrics.empty() ? default_compare_metrics() : o.metrics;
  const auto& columns = results_columns();
  for (const auto& m : metrics) {
    if (std::find(columns.begin(), columns.end(), m) == columns.end()) {
      throw std::invalid_argument("--metric " + m + ": results.csv has no such column");
    }
  }
  for (const auto& [m, tol] : o.tie_tolerance) {
    if (std::find(metrics.begin(), metrics.end(), m) == metrics.end()) {
      throw std::invalid_argument("--tie " + m + ": not one of the compared metrics");
    }
    if (!(tol >= 0.0)) throw std::invalid_argument("--tie " + m + ": must be >= 0");
  }
  const auto tie_of = [&](const std::string& m) {
    const auto it = o.tie_tolerance.find(m);
    return it != o.tie_tolerance.end() ? it->second : default_tie_tolerance(m);
  };
  if (a.rows.empty()) throw std::invalid_argument("compare: the run has no rows");
  std::string baseline = o.baseline;
  if (!b) {
    if (baseline.empty()) baseline = a.methods.front();
    if (std::find(a.methods.begin(), a.methods.end(), baseline) == a.methods.end()) {
      std::string have;
      for (const auto& m : a.methods) have += (have.empty() ? "" : ", ") + m;
      throw std::invalid_argument("--baseline " + baseline + ": the run has methods " + have);
    }
  } else if (!baseline.empty()) {
    throw std::invalid_argument(
        "--baseline: with --against, every method is compared with "
        "itself in the other run");
  }
  const std::vector<std::string> groups =
      o.by == "all" ? std::vector<std::string>{"all"} : a.scenarios;
  const auto scenarios_of = [&](const std::string& group) {
    return group == "all" ? a.scenarios : std::vector<std::string>{group};
  };
  CompareOutcome out;
  const std::string against_label = b ? run_label(o.against) : "";
  for (const auto& group : groups) {
    std::vector<CompareRow> family;
    for (const auto& method : a.methods) {
      if (!b && method == baseline) continue;
      if (b && std::find(b->methods.begin(), b->methods.end(), method) == b->methods.end()) {
        continue;
      }
      for (const auto& metric : metrics) {
        Pairs pairs;
        for (const auto& sc : scenarios_of(group)) {
          for (const auto& p : a.patients) {
            const Opt x = value_of(a.cell(p, sc, method), metric);
            const Opt y = b ? value_of(b->cell(p, sc, method), metric)
                            : value_of(a.cell(p, sc, baseline), metric);
            if (x && y) pairs.emplace_back(*x, *y);
          }
        }
        CompareRow r = compare_pairs(pairs, metric, tie_of(metric), o);
        r.scenario = group;
        r.method = method;
        r.baseline = b ? against_label + ":" + method : baseline;
        family.push_back(std::move(r));
      }
    }
    set_verdicts(family, o.alpha);
    out.rows.insert(out.rows.end(), family.begin(), family.end());
    if (b || a.methods.size() < 2) continue;
    for (const auto& metric : metrics) {
      FriedmanRow f;
      f.scenario = group;
      f.metric = metric;
      f.lower_is_better = lower_is_better(metric);
      f.methods = a.methods;
      std::vector<std::vector<double>> table;
      for (const auto& sc : scenarios_of(group)) {
        for (const auto& p : a.patients) {
          std::vector<double> block;
          for (const auto& m : a.methods) {
            if (const Opt v = value_of(a.cell(p, sc, m), metric)) block.push_back(*v);
          }
          if (block.size() == a.methods.size()) table.push_back(std::move(block));
        }
      }
      if (table.empty()) continue;
      const eval::FriedmanTest t = eval::friedman(table, f.lower_is_better);
      f.blocks = t.blocks;
      f.average_ranks = t.average_ranks;
      f.chi_square = t.chi_square;
      f.p_value = t.p_value;
      f.critical_difference = t.critical_difference;
      out.friedman.push_back(std::move(f));
    }
  }

  return out;
}

CompareOutcome compare_runs(const CompareOptions& o) {
  const RunResults a = load_run_results(o.run);
  std::optional<RunResults> b;
  if (!o.against.empty()) b = load_run_results(o.against);
  if (a.rows.empty()) throw std::runtime_error((o.run / "results.csv").string() + ": no rows");
  CompareOutcome out = compare_results(a, b ? &*b : nullptr, o);
  const std::vector<std::string> groups =
      o.by == "all" ? std::vector<std::string>{"all"} : a.scenarios;
  const std::string against_label = b ? run_label(o.against) : "";
  const std::string baseline = out.rows.empty() ? o.baseline : out.rows.front().baseline;
  const fs::path dir = o.out.empty() ? o.run / "compare" : o.out;
  fs::create_directories(dir / "figures");
  CsvTable csv;
  csv.header = {"scenario",
                "method",
                "baseline",
                "metric",
                "better",
                "pairs",
                "baseline_mean",
                "method_mean",
                "diff_median",
                "diff_median_ci_low",
                "diff_median_ci_high",
                "diff_mean",
                "diff_mean_ci_low",
                "diff_mean_ci_high",
                "wins",
                "ties",
                "losses",
                "tie_tolerance",
                "wilcoxon_w_plus",
                "p_value",
                "p_holm",
                "verdict",
                "level",
                "resamples",
                "seed"};
  const auto num = [](Opt v) { return v ? io::shortest(*v) : std::string(); };
  for (const auto& r : out.rows) {
    csv.rows.push_back({r.scenario,
                        r.method,
                        r.baseline,
                        r.metric,
                        r.lower_is_better ? "lower" : "higher",
                        std::to_string(r.pairs),
                        num(r.baseline_mean),
                        num(r.method_mean),
                        num(r.diff_median),
                        num(r.diff_median_low),
                        num(r.diff_median_high),
                        num(r.diff_mean),
                        num(r.diff_mean_low),
                        num(r.diff_mean_high),
                        std::to_string(r.wins),
                        std::to_string(r.ties),
                        std::to_string(r.losses),
                        io::shortest(r.tie_tolerance),
                        io::shortest(r.w_plus),
                        io::shortest(r.p_value),
                        io::shortest(r.p_holm),
                        r.verdict,
                        io::shortest(o.level),
                        std::to_string(o.resamples),
                        std::to_string(o.seed)});
  }
  out.csv = dir / "compare.csv";
  write_csv(out.csv, csv);
  if (!out.friedman.empty()) {
    CsvTable fc;
    fc.header = {"scenario",   "metric",  "better",
                 "blocks",     "method",  "average_rank",
                 "chi_square", "p_value", "critical_difference"};
    for (const auto& f : out.friedman) {
      for (std::size_t j = 0; j < f.methods.size(); ++j) {
        fc.rows.push_back({f.scenario, f.metric, f.lower_is_better ? "lower" : "higher",
                           std::to_string(f.blocks), f.methods[j], io::shortest(f.average_ranks[j]),
                           io::shortest(f.chi_square), io::shortest(f.p_value),
                           num(f.critical_difference)});
      }
      const fs::path fig =
          dir / "figures" / ("cd_" + file_safe(f.scenario) + "_" + file_safe(f.metric) + ".svg");
      write_cd_diagram(fig, f);
      out.figures.push_back(fig);
    }
    out.friedman_csv = dir / "friedman.csv";
    write_csv(out.friedman_csv, fc);
  }

  // The readable table: per group, a line per comparison, then Friedman's test per metric.
  std::string& s = out.table;
  s += b ? fmt::format("{} against {}: each method's cells paired with the same cells there\n",
                       run_label(o.run), against_label)
         : fmt::format("{}: each method against {}, paired by patient\n", run_label(o.run),
                       baseline);
  s += fmt::format(
      "Δ = method − baseline; {:.0f} % bootstrap intervals ({} resamples, seed {}); "
      "W/T/L = wins/ties/losses for the method; p: Wilcoxon signed-rank, Holm over "
      "each {}'s comparisons\n",
      100 * o.level, o.resamples, o.seed, o.by == "all" ? "run" : "scenario");
  for (const auto& group : groups) {
    s += fmt::format("\n{}\n", group == "all" ? "all scenarios" : group);
    s += fmt::format("  {:<10} {:<32} {:>3} {:>10} {:>28} {:>9} {:>9} {:>9}  {}\n", "method",
                     "metric", "n", "Δ median", "Δ mean [interval]", "W/T/L", "p", "p Holm",
                     "verdict");
    for (const auto& r : out.rows) {
      if (r.scenario != group) continue;
      s += fmt::format("  {:<10} {:<32} {:>3} {:>10} {:>28} {:>9} {:>9} {:>9}  {}\n", r.method,
                       r.metric, r.pairs, g(r.diff_median),
                       r.diff_mean ? fmt::format("{} [{}, {}]", g(r.diff_mean), g(r.diff_mean_low),
                                                 g(r.diff_mean_high))
                                   : "–",
                       fmt::format("{}/{}/{}", r.wins, r.ties, r.losses), p_text(r.p_value),
                       p_text(r.p_holm), r.verdict);
    }
    for (const auto& f : out.friedman) {
      if (f.scenario != group) continue;
      std::vector<std::size_t> order(f.methods.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
        return f.average_ranks[x] < f.average_ranks[y];
      });
      std::string ranks;
      for (const std::size_t i : order) {
        ranks +=
            fmt::format("{}{} {:.2f}", ranks.empty() ? "" : ", ", f.methods[i], f.average_ranks[i]);
      }
      s += fmt::format(
          "  Friedman {}: chi2 {:.2f}, p {}, {} {}; average ranks {}{}\n", f.metric, f.chi_square,
          p_text(f.p_value), f.blocks, o.by == "all" ? "patient x scenario blocks" : "patients",
          ranks,
          f.critical_difference ? fmt::format("; Nemenyi CD {:.2f}", *f.critical_difference) : "");
    }
  }
  return out;
}

}  // namespace tb::reports
