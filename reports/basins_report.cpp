#include "reports/basins_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "eval/basin_stats.hpp"
#include "eval/paired_stats.hpp"
#include "eval/summary.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "reports/csv.hpp"
#include "reports/gnuplot.hpp"

namespace tb::reports {
namespace {

namespace fs = std::filesystem;

std::size_t column(const CsvTable& t, const std::string& name, const fs::path& file) {
  const auto it = std::find(t.header.begin(), t.header.end(), name);
  if (it == t.header.end()) throw std::runtime_error(file.string() + ": no column " + name);
  return static_cast<std::size_t>(it - t.header.begin());
}

std::string markdown_table(const CsvTable& t) {
  std::string o = "|";
  for (const auto& h : t.header) o += " " + h + " |";
  o += "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) o += " --- |";
  o += "\n";
  for (const auto& r : t.rows) {
    o += "|";
    for (const auto& c : r) o += " " + c + " |";
    o += "\n";
  }
  return o;
}

// Success vs rotation level: a line per method and its Wilson band.
std::string success_script(const CsvTable& s, const fs::path& file) {
  const std::size_t m = column(s, "method", file), deg = column(s, "level_deg", file),
                    rate = column(s, "success_rate", file), lo = column(s, "success_low", file),
                    hi = column(s, "success_high", file);
  std::vector<std::string> methods;
  std::map<std::string, std::string> data;
  for (const auto& r : s.rows) {
    if (!data.count(r[m])) methods.push_back(r[m]);
    data[r[m]] += r[deg] + " " + r[rate] + " " + r[lo] + " " + r[hi] + "\n";
  }
  std::string g;
  for (std::size_t i = 0; i < methods.size(); ++i)
    g += fmt::format("$m{} << EOD\n{}EOD\n", i, data[methods[i]]);
  g += "set xlabel 'initial rotation error (deg; translation in proportion)'\n"
       "set ylabel 'success within 2 deg / 10 mm'\nset yrange [0:1.05]\nset key bottom left\n"
       "set grid\nset style fill transparent solid 0.15 noborder\nplot ";
  for (std::size_t i = 0; i < methods.size(); ++i) {
    g += fmt::format(
        "{}$m{} using 1:3:4 with filledcurves lc {} notitle, $m{} using 1:2 with linespoints "
        "lc {} lw 2 title \"{}\"",
        i ? ", " : "", i, i + 1, i, i + 1, gnuplot_quote(methods[i]));
  }
  return g + "\n";
}

// The empirical CDF of the final rotation error per method (a failed run never arrives).
std::string cdf_script(const CsvTable& t, const fs::path& file) {
  const std::size_t m = column(t, "method", file), rot = column(t, "rotation_error_deg", file),
                    status = column(t, "status", file);
  std::vector<std::string> methods;
  std::map<std::string, std::vector<double>> errors;
  std::map<std::string, std::size_t> runs;
  for (const auto& r : t.rows) {
    if (!runs.count(r[m])) methods.push_back(r[m]);
    ++runs[r[m]];
    double v = 0.0;
    if (r[status] == "ok" && io::parse_number(r[rot], v)) errors[r[m]].push_back(v);
  }
  std::string g;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    auto& e = errors[methods[i]];
    std::sort(e.begin(), e.end());
    g += fmt::format("$c{} << EOD\n0 0\n", i);
    for (std::size_t k = 0; k < e.size(); ++k)
      g += fmt::format("{} {}\n", io::shortest(e[k]),
                       io::shortest(static_cast<double>(k + 1) / runs[methods[i]]));
    g += "EOD\n";
  }
  g += "set xlabel 'final rotation error (deg)'\nset ylabel 'fraction of runs'\n"
       "set logscale x\nset xrange [0.05:90]\nset yrange [0:1.02]\nset key bottom right\n"
       "set grid\nset arrow from 2, graph 0 to 2, graph 1 nohead dt 2\nplot ";
  for (std::size_t i = 0; i < methods.size(); ++i)
    g += fmt::format("{}$c{} using 1:2 with steps lc {} lw 2 title \"{}\"", i ? ", " : "", i, i + 1,
                     gnuplot_quote(methods[i]));
  return g + "\n";
}

std::string fixed(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : std::string("");
}

}  // namespace

std::string compare_basins(const fs::path& out, std::string baseline, double alpha) {
  const fs::path file = out / "basins.csv";
  const CsvTable t = read_csv(file);
  const std::size_t cp = column(t, "pair", file), cm = column(t, "method", file),
                    cl = column(t, "level", file), cd = column(t, "draw", file),
                    cdeg = column(t, "level_deg", file), cs = column(t, "success", file),
                    cr = column(t, "rotation_error_deg", file), cst = column(t, "status", file);
  std::vector<std::string> methods;
  std::map<std::string, std::string> level_deg;
  // (method, level) -> (pair/draw -> (success, rotation error; a failed run 180°))
  std::map<std::pair<std::string, std::string>, std::map<std::string, std::pair<bool, double>>>
      runs;
  for (const auto& r : t.rows) {
    if (std::find(methods.begin(), methods.end(), r[cm]) == methods.end()) methods.push_back(r[cm]);
    level_deg[r[cl]] = r[cdeg];
    double rot = 180.0;
    if (r[cst] == "ok") io::parse_number(r[cr], rot);
    runs[{r[cm], r[cl]}][r[cp] + "/" + r[cd]] = {r[cs] == "true", rot};
  }
  if (methods.empty()) throw std::runtime_error(file.string() + ": no runs");
  if (baseline.empty()) baseline = methods.front();
  if (std::find(methods.begin(), methods.end(), baseline) == methods.end())
    throw std::invalid_argument("--baseline " + baseline + ": not a method of " + file.string());
  std::vector<std::string> levels;
  for (const auto& [l, deg] : level_deg) levels.push_back(l);
  std::sort(levels.begin(), levels.end(),
            [](const std::string& a, const std::string& b) { return std::stoi(a) < std::stoi(b); });
  CsvTable c;
  c.header = {"method",
              "baseline",
              "level",
              "level_deg",
              "pairs",
              "method_successes",
              "baseline_successes",
              "only_method",
              "only_baseline",
              "mcnemar_p",
              "rotation_diff_median_deg",
              "rotation_diff_low_deg",
              "rotation_diff_high_deg",
              "wilcoxon_p",
              "p_holm",
              "verdict"};
  std::vector<double> p_success, p_rotation;
  struct Row {
    CsvRow cells;
    int only_m, only_b;
    double w_plus, w_minus;
  };
  std::vector<Row> rows;
  for (const auto& m : methods) {
    if (m == baseline) continue;
    for (const auto& l : levels) {
      const auto& a = runs[{m, l}];
      const auto& b = runs[{baseline, l}];
      int ms = 0, bs = 0, only_m = 0, only_b = 0;
      std::vector<double> d;
      for (const auto& [k, run] : a) {
        const auto it = b.find(k);
        if (it == b.end()) continue;
        ms += run.first;
        bs += it->second.first;
        only_m += run.first && !it->second.first;
        only_b += !run.first && it->second.first;
        d.push_back(run.second - it->second.second);
      }
      const double pm = eval::mcnemar_exact_p(only_m, only_b);
      const eval::SignedRankTest w = eval::wilcoxon_signed_rank(d, 0.01);
      const auto ci = eval::bootstrap_interval(d, eval::Statistic::Median, 0.95, 2000, 1);
      p_success.push_back(pm);
      p_rotation.push_back(w.p_value);
      rows.push_back(
          {{m, baseline, l, level_deg[l], std::to_string(d.size()), std::to_string(ms),
            std::to_string(bs), std::to_string(only_m), std::to_string(only_b), fixed(pm, 4),
            d.empty() ? "" : fixed(eval::median(d), 3), ci ? fixed(ci->low, 3) : "",
            ci ? fixed(ci->high, 3) : "", fixed(w.p_value, 4)},
           only_m,
           only_b,
           w.w_plus,
           w.w_minus});
    }
  }
  // One family: the success tests of every method and level (the verdict's), Holm-adjusted.
  const std::vector<double> holm = eval::holm_adjust(p_success);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    Row& r = rows[i];
    std::string verdict = "no difference";
    if (r.only_m + r.only_b == 0)
      verdict = "tie";
    else if (holm[i] < alpha)
      verdict = r.only_m > r.only_b ? "better" : "worse";
    r.cells.push_back(fixed(holm[i], 4));
    r.cells.push_back(verdict);
    c.rows.push_back(r.cells);
  }
  write_csv(out / "basins_compare.csv", c);
  std::string text = fmt::format("{:<16} {:>7} {:>6} {:>9} {:>9} {:>10} {:>8}  {}\n", "method",
                                 "level", "pairs", "succ", "baseline", "McNemar p", "Holm p",
                                 "verdict (success vs " + baseline + ")");
  for (const auto& r : c.rows)
    text += fmt::format("{:<16} {:>6}° {:>6} {:>9} {:>9} {:>10} {:>8}  {}\n", r[0], r[3], r[4],
                        r[5], r[6], r[9], r[14], r[15]);
  return text + "wrote " + (out / "basins_compare.csv").string() + "\n";
}

int write_basins_report(const fs::path& out) {
  const CsvTable trials = read_csv(out / "basins.csv");
  const CsvTable summary = read_csv(out / "basins_summary.csv");
  const CsvTable radius = read_csv(out / "basins_radius.csv");
  int figures = 0;
  std::string md = "# Convergence basins\n\n";
  md +=
      "Each method started from the true motion composed with a perturbation of the level's "
      "rotation (about a uniformly drawn axis) and translation (in a uniformly drawn "
      "direction); success is a final error within 2° and 10 mm. The basin radius is the "
      "largest level up to which every level succeeds in at least 90 % of the runs (-1: not "
      "even the smallest). Protocol: `basins.yaml`; every run: `basins.csv` (docs/basins.md).\n\n";
  md += "## Basin radius\n\n" + markdown_table(radius) + "\n";
  if (gnuplot_available()) {
    fs::create_directories(out / "figures");
    render_gnuplot(out / "figures" / "basins_success",
                   success_script(summary, out / "basins_summary.csv"), 960, 480);
    render_gnuplot(out / "figures" / "basins_cdf", cdf_script(trials, out / "basins.csv"), 960,
                   480);
    figures = 2;
    md +=
        "## Success vs perturbation\n\nWith Wilson's 95 % interval as a band "
        "(`figures/basins_success.svg`, `.pdf`).\n\n![success](figures/basins_success.png)\n\n";
    md +=
        "## Final rotation error\n\nThe cumulative distribution over every level and draw; a "
        "run that failed never arrives (`figures/basins_cdf.svg`, `.pdf`).\n\n"
        "![cdf](figures/basins_cdf.png)\n\n";
  } else {
    md +=
        "Figures skipped: `gnuplot` was not found (scripts/install-deps.sh installs Debian's "
        "gnuplot-nox).\n\n";
  }
  md += "## Per method and level\n\n" + markdown_table(summary);
  io::write_text_file(out / "basins.md", md);
  return figures;
}

}  // namespace tb::reports
