#include "reports/results.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "pipeline/io/yaml_util.hpp"
#include "reports/consensus.hpp"

namespace tb::reports {
namespace {

std::vector<std::string> make_columns() {
  std::vector<std::string> c = {"patient",      "scenario",    "method",        "status",
                                "message",      "site",        "profile",       "schema_version",
                                "git_revision", "config_hash", "footage_frames"};
  for (const char* v : {"left", "frontal", "right"}) c.push_back(std::string("frame_") + v);
  for (const char* v : {"left", "frontal", "right"}) c.push_back(std::string("pose_hit_") + v);
  for (const char* v : {"left", "frontal", "right"})
    c.push_back(std::string("pose_distance_") + v + "_frames");
  for (const char* v : {"left", "frontal", "right"})
    c.push_back(std::string("pose_distance_") + v + "_pct");
  for (const char* m : {"jaccard", "dice", "missing_area"}) {
    for (const char* s : {"wPC_F", "rPC_F", "rPC_R", "rPC_L"}) {
      c.push_back(std::string(m) + "_" + s + (std::string(m) == "missing_area" ? "_pct" : ""));
    }
  }
  for (const char* dir : {"ref_to_model", "model_to_ref"}) {
    for (const char* stat : {"mean", "median", "rms", "p95", "hausdorff"})
      c.push_back(std::string(stat) + "_" + dir + "_mm");
  }
  c.push_back("hausdorff_mm");
  c.push_back("model_points");
  for (const char* side : {"left", "right"}) {
    const std::string s = side;
    for (const std::string& n :
         {"rotation_error_" + s + "_deg", "translation_error_" + s + "_mm",
          "pre_rotation_error_" + s + "_deg", "pre_translation_error_" + s + "_mm",
          "coarse_rotation_error_" + s + "_deg", "coarse_translation_error_" + s + "_mm",
          "converged_" + s, "reason_" + s, "iterations_" + s, "fitness_" + s + "_mm2",
          "inlier_rms_" + s + "_mm", "identity_flag_" + s, "iteration_cap_hit_" + s,
          "coarse_accepted_" + s, "coarse_turn_" + s + "_deg", "keypoints_" + s})
      c.push_back(n);
  }
  for (const char* t : {"poses", "segmentation", "clouds", "registration", "registration_left",
                        "registration_right", "model", "evaluation", "cell"})
    c.push_back(std::string("time_") + t + "_ms");
  // Schema 2: the pose smoothing's sigma used (adapted on short footage) and the stages' notes.
  c.push_back("pose_sigma_frames");
  c.push_back("notes");
  // Schema 3: model->reference inside the reference's footprint, and the Tanks and Temples
  // scores (docs/metrics.md).
  for (const char* stat : {"mean", "median", "p95", "hausdorff"})
    c.push_back(std::string(stat) + "_model_to_ref_footprint_mm");
  c.push_back("footprint_model_points_pct");
  for (const char* tau : {"2", "5", "10"}) {
    for (const char* score : {"precision", "recall", "fscore"})
      c.push_back(std::string(score) + "_" + tau + "mm_pct");
  }
  // and the fine registration's own time per lateral view (time_registration_* adds the
  // pre-alignment and the coarse stage).
  c.push_back("time_fine_left_ms");
  c.push_back("time_fine_right_ms");
  // Schema 4: how the reference was placed in the model's frame (given: the dataset's
  // T_frontal_reference.txt; icp: aligned to the frontal view) and the frontal view's median
  // distance to it after an icp alignment.
  c.push_back("reference_alignment");
  c.push_back("reference_alignment_median_mm");
  // Schema 5: the surface from the model (a sweep with `mesh: true`; docs/surface.md), its
  // holes, and its distances to the reference (mesh -> reference over the surface, inside the
  // footprint too; reference -> mesh to its triangles).
  for (const char* col : {"mesh_triangles", "mesh_area_mm2", "mesh_holes", "mesh_hole_area_mm2",
                          "mean_mesh_to_ref_mm", "mean_mesh_to_ref_footprint_mm",
                          "mean_ref_to_mesh_mm", "hausdorff_mesh_mm", "time_mesh_ms"})
    c.push_back(col);
  // Schema 6: the clinical measures on that surface against ground_truth/breasts.yaml
  // (docs/clinical.md): volumes and their errors, nipples, asymmetry, distances, the folds; the
  // reference scan's own volume and nipple errors; each breast's treatment.
  for (const char* col :
       {"breast_volume_left_ml", "breast_volume_right_ml", "breast_volume_error_left_ml",
        "breast_volume_error_right_ml", "breast_volume_error_left_pct",
        "breast_volume_error_right_pct", "nipple_error_left_mm", "nipple_error_right_mm",
        "volume_asymmetry_error_pp", "inter_nipple_error_mm", "notch_nipple_error_left_mm",
        "notch_nipple_error_right_mm", "fold_difference_error_mm", "treatment_left",
        "treatment_right", "reference_breast_volume_error_left_pct",
        "reference_breast_volume_error_right_pct", "reference_nipple_error_left_mm",
        "reference_nipple_error_right_mm", "time_clinical_ms",
        // and, for a scenario with `color_transfer: true` and a reference
        // with vertex colours, the colours' CIEDE2000 to it before and after
        // the transfer, and at the seams (docs/color.md).
        "color_de00_raw_mean", "color_de00_raw_p95", "color_de00_mean", "color_de00_p95",
        "color_seam_raw_de00", "color_seam_de00", "color_uncolored_pct", "color_points",
        "time_color_ms"})
    c.push_back(col);
  // Schema 7: with `color_interpolation: true`, the lateral points the previous framework's
  // first two steps recoloured from the frontal view (closest point; on the nipple's spheres).
  c.push_back("color_from_frontal_points");
  c.push_back("color_interpolated_points");
  // Schema 8: quality flags without truth (docs/quality.md): each lateral view's overlap with the
  // frontal half, the turn and its axis' tilt from the vertical; the verdict and its reasons.
  for (const char* side : {"left", "right"}) {
    const std::string s = side;
    for (const std::string& n :
         {"overlap_" + s + "_pct", "turn_" + s + "_deg", "axis_tilt_" + s + "_deg"})
      c.push_back(n);
  }
  // and the final estimates ("qw qx qy qz tx ty tz", T_frontal_lateral) with each method's
  // deviation from its group's consensus (reports/consensus.hpp).
  for (const char* side : {"left", "right"}) {
    const std::string s = side;
    for (const std::string& n : {"estimate_" + s, "method_deviation_" + s + "_deg",
                                 "method_deviation_" + s + "_mm", "methods_agree_" + s})
      c.push_back(n);
  }
  c.push_back("suspect");
  c.push_back("suspect_reasons");
  return c;
}

const std::string kEmpty;

}  // namespace

const std::vector<std::string>& results_columns() {
  static const std::vector<std::string> columns = make_columns();
  return columns;
}

bool is_timing_column(const std::string& column) { return column.rfind("time_", 0) == 0; }

void ResultRow::set(const std::string& column, std::string value) {
  const auto& cols = results_columns();
  if (std::find(cols.begin(), cols.end(), column) == cols.end()) {
    throw std::logic_error("results.csv has no column '" + column + "'");
  }
  cells_[column] = std::move(value);
}

void ResultRow::set(const std::string& column, std::optional<double> value) {
  set(column, value && std::isfinite(*value) ? io::shortest(*value) : std::string());
}

void ResultRow::set_flag(const std::string& column, std::optional<bool> value) {
  set(column, value ? std::string(*value ? "true" : "false") : std::string());
}

const std::string& ResultRow::text(const std::string& column) const {
  const auto it = cells_.find(column);
  return it == cells_.end() ? kEmpty : it->second;
}

std::optional<double> ResultRow::number(const std::string& column) const {
  const std::string& t = text(column);
  if (t == "true") return 1.0;
  if (t == "false") return 0.0;
  double v = 0.0;
  if (t.empty() || !io::parse_number(t, v)) return std::nullopt;
  return v;
}

std::string ResultRow::key() const {
  return text("patient") + "/" + text("scenario") + "/" + text("method");
}

CsvRow ResultRow::cells() const {
  CsvRow out;
  for (const auto& c : results_columns()) out.push_back(text(c));
  return out;
}

ResultRow ResultRow::from_cells(const CsvRow& header, const CsvRow& cells) {
  ResultRow r;
  for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i)
    r.cells_[header[i]] = cells[i];
  return r;
}

std::string results_line(const ResultRow& row) {
  CsvTable t;
  for (std::string cell : row.cells()) {
    std::replace(cell.begin(), cell.end(), '\n', ' ');
    std::replace(cell.begin(), cell.end(), '\r', ' ');
    t.header.push_back(std::move(cell));
  }
  return to_csv(t);
}

std::string results_header_line() {
  CsvTable t;
  t.header = results_columns();
  return to_csv(t);
}

std::vector<ResultRow> read_results(const std::filesystem::path& file, bool drop_torn_tail) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open results.csv");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (drop_torn_tail && !text.empty() && text.back() != '\n') {
    const auto last = text.find_last_of('\n');
    text.erase(last == std::string::npos ? 0 : last + 1);
  }
  const CsvTable t = parse_csv(text, file.string());
  // An older schema's header is a prefix of this one's (columns are only ever appended): its rows
  // read with the newer columns empty.
  const auto& columns = results_columns();
  const bool older = t.header.size() >= kResultsSchemaV1Columns &&
                     t.header.size() < columns.size() &&
                     std::equal(t.header.begin(), t.header.end(), columns.begin());
  if (t.header != columns && !older) {
    throw std::runtime_error(file.string() + ": not a results.csv of schema version " +
                             std::to_string(kResultsSchemaVersion) +
                             " (its header differs from this torsobench's columns)");
  }
  std::vector<ResultRow> rows;
  for (const auto& cells : t.rows) rows.push_back(ResultRow::from_cells(t.header, cells));
  return rows;
}

void write_results(const std::filesystem::path& file, const std::vector<ResultRow>& rows) {
  CsvTable t;
  t.header = results_columns();
  for (const auto& r : rows) {
    CsvRow cells = r.cells();
    for (auto& cell : cells) {
      std::replace(cell.begin(), cell.end(), '\n', ' ');
      std::replace(cell.begin(), cell.end(), '\r', ' ');
    }
    t.rows.push_back(std::move(cells));
  }
  write_csv(file, t);
}

std::map<std::string, std::string> read_run_manifest(const std::filesystem::path& run_dir) {
  const std::filesystem::path file = run_dir / "run.yaml";
  std::map<std::string, std::string> m;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string v = line.substr(colon + 1);
    while (!v.empty() && v.front() == ' ') v.erase(v.begin());
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    m[line.substr(0, colon)] = v;
  }
  return m;
}

const ResultRow* RunResults::cell(const std::string& patient, const std::string& scenario,
                                  const std::string& method) const {
  const auto it = by_key.find(patient + "/" + scenario + "/" + method);
  return it == by_key.end() ? nullptr : &rows[it->second];
}

std::vector<const ResultRow*> RunResults::ok_cells(const std::string& scenario,
                                                   const std::string& method) const {
  std::vector<const ResultRow*> out;
  for (const auto& p : patients) {
    const ResultRow* c = cell(p, scenario, method);
    if (c && c->text("status") == "ok") out.push_back(c);
  }
  return out;
}

std::vector<double> RunResults::ok_values(const std::string& scenario, const std::string& method,
                                          const std::string& column) const {
  std::vector<double> out;
  for (const ResultRow* c : ok_cells(scenario, method))
    if (const std::optional<double> v = c->number(column)) out.push_back(*v);
  return out;
}

const ResultRow* RunResults::patient_row(const std::string& patient) const {
  const ResultRow* first = nullptr;
  for (const auto& r : rows) {
    if (r.text("patient") != patient) continue;
    if (!first) first = &r;
    if (!r.text("footage_frames").empty()) return &r;
  }
  return first;
}

RunResults load_run_results(const std::filesystem::path& run_dir) {
  RunResults run;
  run.rows = read_results(run_dir / "results.csv");
  apply_method_consensus(run.rows);  // an interrupted run's rows have no consensus yet
  const auto add_unique = [](std::vector<std::string>& v, const std::string& s) {
    if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
  };
  for (std::size_t i = 0; i < run.rows.size(); ++i) {
    const ResultRow& r = run.rows[i];
    add_unique(run.patients, r.text("patient"));
    add_unique(run.scenarios, r.text("scenario"));
    add_unique(run.methods, r.text("method"));
    run.by_key[r.key()] = i;
  }
  run.manifest = read_run_manifest(run_dir);
  return run;
}

}  // namespace tb::reports
