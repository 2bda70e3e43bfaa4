#include "reports/csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "eval/summary.hpp"

namespace tb::reports {

std::string csv_escape(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string out = "\"";
  for (const char c : cell) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string to_csv(const CsvTable& t) {
  std::string out;
  auto line = [&](const CsvRow& row) {
    for (std::size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + csv_escape(row[i]);
    out += "\n";
  };
  line(t.header);
  for (const auto& r : t.rows) line(r);
  return out;
}

void write_csv(const std::filesystem::path& file, const CsvTable& table) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << to_csv(table);
    if (!out) throw std::runtime_error(file.string() + ": cannot write the CSV file");
  }
  std::filesystem::rename(tmp, file);
}

std::string fixed(std::optional<double> v, int decimals) {
  if (!v || !std::isfinite(*v)) return "";
  return fmt::format("{:.{}f}", *v, decimals);
}

CsvTable ThesisTable::build() const {
  CsvTable t;
  t.header = header;
  t.header.insert(t.header.end(), extra_header.begin(), extra_header.end());
  const std::size_t n_values = header.size() - static_cast<std::size_t>(label_columns);
  std::vector<std::vector<double>> columns(n_values);
  for (const auto& p : patients) {
    CsvRow row = p.labels;
    row.resize(static_cast<std::size_t>(label_columns));
    for (std::size_t c = 0; c < n_values; ++c) {
      const std::optional<double> v = c < p.values.size() ? p.values[c] : std::nullopt;
      row.push_back(fixed(v, decimals));
      if (v && std::isfinite(*v)) columns[c].push_back(*v);
    }
    CsvRow extra = p.extra;
    extra.resize(extra_header.size());
    row.insert(row.end(), extra.begin(), extra.end());
    t.rows.push_back(row);
  }
  const char* names[3] = {"Average", "Median", "Standard deviation"};
  for (int s = 0; s < 3; ++s) {
    CsvRow row(static_cast<std::size_t>(label_columns), "");
    row[0] = names[s];
    for (const auto& col : columns) {
      if (col.empty()) {
        row.emplace_back();
        continue;
      }
      const eval::TableSummary ts = eval::table_summary(col);
      row.push_back(fixed(s == 0 ? ts.average : s == 1 ? ts.median : ts.std, decimals));
    }
    row.resize(t.header.size());
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace tb::reports
