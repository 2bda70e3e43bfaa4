#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace tb::io {

inline constexpr const char* kDatasetFormat = "torsobench-dataset/1";

// dataset.yaml
struct DatasetInfo {
  std::string format = kDatasetFormat;
  std::string name;
  std::vector<std::string> patients;
};

// <patient>/patient.yaml
struct PatientInfo {
  std::string id;
  std::string site;             // acquisition site, e.g. "London"
  double frame_rate_hz = 15.0;  // nominal
  std::string sensor = "kinect_v1";
  std::string notes;
};

DatasetInfo read_dataset_info(const std::filesystem::path& dataset_dir);
void write_dataset_info(const std::filesystem::path& dataset_dir, const DatasetInfo& info);

PatientInfo read_patient_info(const std::filesystem::path& file);
void write_patient_info(const std::filesystem::path& file, const PatientInfo& info);

// The fixed paths of one patient folder (dataset format v1).
struct PatientPaths {
  explicit PatientPaths(std::filesystem::path patient_root);

  std::filesystem::path root;
  std::filesystem::path patient_yaml;
  std::filesystem::path calibration_yaml;
  std::filesystem::path depth_dir;
  std::filesystem::path color_dir;
  std::filesystem::path poses_yaml;
  std::filesystem::path masks_dir;
  std::filesystem::path reference_ply;
  std::filesystem::path T_frontal_reference_txt;
  std::filesystem::path frames_csv;
  std::filesystem::path landmarks_yaml;  // optional (landmarks.hpp)
  std::filesystem::path breasts_yaml;    // optional, synthetic (docs/clinical.md)
  std::filesystem::path hd_dir;          // optional: HD photos of the picks (docs/color.md)
  std::filesystem::path labels_dir;

  std::filesystem::path mask(const std::string& name) const { return masks_dir / (name + ".png"); }
  // The HD photo of a view (left, frontal, right) and its body mask.
  std::filesystem::path hd_photo(const std::string& view) const { return hd_dir / (view + ".png"); }
  std::filesystem::path hd_mask(const std::string& view) const {
    return hd_dir / (view + "_mask.png");
  }
  std::filesystem::path label(const std::string& id_text) const {
    return labels_dir / (id_text + ".png");
  }
};

}  // namespace tb::io
