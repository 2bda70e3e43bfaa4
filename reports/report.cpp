#include "reports/report.hpp"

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

namespace tb::reports {
namespace {

using namespace report_detail;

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
      const std::vector<double> v = run.ok_values(sc, m, "mean_ref_to_model_mm");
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
  w.agreement();
  w.repeatability();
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
