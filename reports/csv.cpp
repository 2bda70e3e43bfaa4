#include "reports/csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iterator>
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

CsvTable parse_csv(const std::string& text, const std::string& source) {
  std::vector<CsvRow> rows;
  std::vector<std::size_t> lines;  // the line each row starts on
  CsvRow row;
  std::string cell;
  bool quoted = false, any = false;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (!any) lines.push_back(line);
    any = true;
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(std::move(cell));
      cell.clear();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      row.push_back(std::move(cell));
      cell.clear();
      rows.push_back(std::move(row));
      row.clear();
      any = false;
      ++line;
    } else {
      cell += c;
    }
  }
  if (quoted) throw std::runtime_error(source + ": an unterminated quoted cell at the end");
  if (any) {
    row.push_back(std::move(cell));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw std::runtime_error(source + ": empty, expected a header row");
  CsvTable t;
  t.header = std::move(rows.front());
  for (std::size_t r = 1; r < rows.size(); ++r) {
    if (rows[r].size() != t.header.size()) {
      throw std::runtime_error(fmt::format("{}: line {} has {} cells, the header has {}", source,
                                           lines[r], rows[r].size(), t.header.size()));
    }
    t.rows.push_back(std::move(rows[r]));
  }
  return t;
}

CsvTable read_csv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open the CSV file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_csv(text, file.string());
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
