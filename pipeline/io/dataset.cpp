#include "pipeline/io/dataset.hpp"

#include <set>
#include <sstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::io {
namespace {

std::string quoted(const std::string& s) { return yaml_quoted(s); }  // ids like 007 stay text

bool valid_patient_id(const std::string& id) {
  if (id.empty() || id == "." || id == "..") return false;
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

PatientPaths::PatientPaths(std::filesystem::path patient_root)
    : root(std::move(patient_root)),
      patient_yaml(root / "patient.yaml"),
      calibration_yaml(root / "calibration.yaml"),
      depth_dir(root / "depth"),
      color_dir(root / "color"),
      poses_yaml(root / "annotations" / "poses.yaml"),
      masks_dir(root / "annotations" / "masks"),
      reference_ply(root / "ground_truth" / "reference.ply"),
      T_frontal_reference_txt(root / "ground_truth" / "T_frontal_reference.txt"),
      frames_csv(root / "ground_truth" / "frames.csv"),
      landmarks_yaml(root / "ground_truth" / "landmarks.yaml"),
      breasts_yaml(root / "ground_truth" / "breasts.yaml"),
      hd_dir(root / "ground_truth" / "hd"),
      labels_dir(root / "ground_truth" / "labels") {}

DatasetInfo read_dataset_info(const std::filesystem::path& dataset_dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dataset_dir, ec)) {
    throw DatasetError(dataset_dir, "dataset folder is missing");
  }
  const auto file = dataset_dir / "dataset.yaml";
  const YAML::Node root = load_yaml_file(file);
  reject_unknown_keys(root, {"format", "name", "patients"}, file);
  DatasetInfo info;
  info.format = as_string(require_key(root, "format", file), "format", file);
  if (info.format != kDatasetFormat) {
    throw DatasetError(file, "unsupported format '" + info.format + "' (this build reads '" +
                                 kDatasetFormat + "')");
  }
  info.name = as_string(require_key(root, "name", file), "name", file);
  const YAML::Node patients = require_key(root, "patients", file);
  if (!patients.IsSequence()) throw DatasetError(file, "'patients' must be a list of patient ids");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < patients.size(); ++i) {
    const std::string id = as_string(patients[i], "patients[" + std::to_string(i) + "]", file);
    if (!valid_patient_id(id)) {
      throw DatasetError(file,
                         "patient id '" + id + "' may hold only letters, digits, '_', '-' and '.'");
    }
    if (!seen.insert(id).second)
      throw DatasetError(file, "patient id '" + id + "' is listed twice");
    info.patients.push_back(id);
  }
  return info;
}

void write_dataset_info(const std::filesystem::path& dataset_dir, const DatasetInfo& info) {
  std::ostringstream out;
  out << "format: " << kDatasetFormat << "\n"
      << "name: " << quoted(info.name) << "\n"
      << "patients:\n";
  for (const auto& p : info.patients) out << "  - " << quoted(p) << "\n";
  write_text_file(dataset_dir / "dataset.yaml", out.str());
}

PatientInfo read_patient_info(const std::filesystem::path& file) {
  const YAML::Node root = load_yaml_file(file);
  reject_unknown_keys(root, {"id", "site", "frame_rate_hz", "sensor", "notes"}, file);
  PatientInfo p;
  p.id = as_string(require_key(root, "id", file), "id", file);
  p.frame_rate_hz =
      as_finite_double(require_key(root, "frame_rate_hz", file), "frame_rate_hz", file);
  if (!(p.frame_rate_hz > 0.0)) throw DatasetError(file, "'frame_rate_hz' must be positive");
  if (root["site"].IsDefined()) p.site = as_string(root["site"], "site", file);
  if (root["sensor"].IsDefined()) p.sensor = as_string(root["sensor"], "sensor", file);
  if (root["notes"].IsDefined()) p.notes = as_string(root["notes"], "notes", file);
  return p;
}

void write_patient_info(const std::filesystem::path& file, const PatientInfo& p) {
  std::ostringstream out;
  out << "id: " << quoted(p.id) << "\n"
      << "site: " << quoted(p.site) << "\n"
      << "frame_rate_hz: " << shortest(p.frame_rate_hz) << "\n"
      << "sensor: " << quoted(p.sensor) << "\n"
      << "notes: " << quoted(p.notes) << "\n";
  write_text_file(file, out.str());
}

}  // namespace tb::io
