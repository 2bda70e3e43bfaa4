#pragma once

// The report's internals, shared by its parts and by nothing outside reports/: report.cpp
// (write_report: the order of the sections), report_render.cpp (the document as Markdown and
// HTML), report_thesis.cpp (the thesis's tables B.1-B.24 and figures 5.1-5.4) and
// report_sections.cpp (what the thesis did not have: suspect and failed cells, surface,
// clinical, colour, the paired headline, convergence).

#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "eval/summary.hpp"
#include "reports/csv.hpp"
#include "reports/gnuplot.hpp"
#include "reports/report.hpp"
#include "reports/results.hpp"
#include "reports/thesis_reference.hpp"

namespace tb::reports::report_detail {

namespace fs = std::filesystem;
using Opt = std::optional<double>;

inline std::string f2(Opt v, int d = 2) { return v ? fixed(v, d) : "–"; }
inline std::string pm(Opt mean, Opt sd, int d = 2) {
  if (!mean) return "–";
  return sd ? fmt::format("{:.{}f} ± {:.{}f}", *mean, d, *sd, d) : fixed(mean, d);
}
inline std::string diff(Opt ours, Opt thesis, int d = 2) {
  if (!ours || !thesis) return "–";
  return fmt::format("{:+.{}f}", *ours - *thesis, d);
}

inline Opt mean_of(const std::vector<double>& v) {
  return v.empty() ? Opt() : Opt(eval::table_summary(v).average);
}

// A Markdown/HTML document as a list of blocks, rendered twice.
struct Block {
  enum Kind { Heading, Text, Table, Image } kind = Text;
  int level = 2;
  std::string text;
  CsvTable table;
};

std::string render_markdown(const std::vector<Block>& doc);
std::string render_html(const std::vector<Block>& doc, const std::string& title);

// "S1".."S4" -> 0..3; -1 for a scenario the thesis did not have.
inline int thesis_scenario(const std::string& s) {
  if (s.size() == 2 && s[0] == 'S' && s[1] >= '1' && s[1] <= '4') return s[1] - '1';
  return -1;
}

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
  void agreement();
  void repeatability();
  void color();
  // Per scenario x method: the cells measured (those with cols[0]) and each column's mean over
  // the patients' ok cells; no rows when no cell has cols[0].
  CsvTable averages(const std::vector<std::string>& cols) const;
  void failed_cells();
  void suspect_cells();
  void paired_headline();
  void convergence();
};

}  // namespace tb::reports::report_detail
