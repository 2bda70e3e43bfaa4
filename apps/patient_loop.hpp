#pragma once

// Helpers shared by the per-patient subcommands (poses, segment): which patients to run, and
// how many of them failed. A broken patient becomes a row with its message; the others run.

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/io/dataset.hpp"

namespace tb::app {

// The dataset's patients, or the `wanted` subset (each must be in the dataset).
inline std::vector<std::string> dataset_patients(const std::filesystem::path& dataset,
                                                 const std::vector<std::string>& wanted) {
  const io::DatasetInfo info = io::read_dataset_info(dataset);
  if (wanted.empty()) return info.patients;
  for (const auto& id : wanted) {
    if (std::find(info.patients.begin(), info.patients.end(), id) == info.patients.end()) {
      throw std::invalid_argument("--patient " + id + ": not a patient of " +
                                  (dataset / "dataset.yaml").string());
    }
  }
  return wanted;
}

template <typename Row>
int count_failed(const std::vector<Row>& rows) {
  return static_cast<int>(
      std::count_if(rows.begin(), rows.end(), [](const Row& r) { return r.status != "ok"; }));
}

}  // namespace tb::app
