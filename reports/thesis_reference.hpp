#pragma once

// The thesis's reported numbers (reports/thesis_reference/*.tsv, transcribed from the thesis's
// tables 5.1-5.5 and B.1-B.24), read for the report's side-by-side comparison.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tb::reports {

struct ReferenceTable {
  std::string id;                              // "5_1", "B_13", ...
  std::string caption;                         // the first line, without "# "
  std::vector<std::vector<std::string>> rows;  // tab-separated cells, caption excluded

  // The first row whose first cell equals `label` (case-insensitive), or nullptr.
  const std::vector<std::string>* row(const std::string& label) const;
  // The column index of the first header cell equal to `name` (spaces ignored,
  // case-insensitive), searched in the first rows; -1 when absent.
  int column(const std::string& name) const;
  // The number in row `label`, column `col`; nullopt when absent or not a number.
  std::optional<double> number(const std::string& label, int col) const;
};

// Reads <dir>/table_<id>.tsv; throws std::runtime_error naming the file.
ReferenceTable read_reference_table(const std::filesystem::path& dir, const std::string& id);

// "0.89 ± 0.03" -> {0.89, 0.03}; a plain number -> {v, nullopt}.
std::pair<std::optional<double>, std::optional<double>> parse_plus_minus(const std::string& cell);

// The repository's reports/thesis_reference folder, as built in (TORSOBENCH_REFERENCE_DIR in the
// environment overrides it).
std::filesystem::path default_reference_dir();

}  // namespace tb::reports
