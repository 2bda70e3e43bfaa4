#include "reports/thesis_reference.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace tb::reports {
namespace {

std::string squash(const std::string& s) {  // lower case, spaces removed
  std::string o;
  for (const char c : s) {
    if (!std::isspace(static_cast<unsigned char>(c)))
      o += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return o;
}

std::optional<double> to_number(const std::string& s) {
  const std::string t = squash(s);
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || *end != '\0') return std::nullopt;
  return v;
}

}  // namespace

const std::vector<std::string>* ReferenceTable::row(const std::string& label) const {
  for (const auto& r : rows) {
    if (!r.empty() && squash(r[0]) == squash(label)) return &r;
  }
  return nullptr;
}

int ReferenceTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < rows.size() && i < 3; ++i) {
    for (std::size_t c = 0; c < rows[i].size(); ++c) {
      if (squash(rows[i][c]) == squash(name)) return static_cast<int>(c);
    }
  }
  return -1;
}

std::optional<double> ReferenceTable::number(const std::string& label, int col) const {
  const auto* r = row(label);
  if (!r || col < 0 || static_cast<std::size_t>(col) >= r->size()) return std::nullopt;
  return parse_plus_minus((*r)[static_cast<std::size_t>(col)]).first;
}

ReferenceTable read_reference_table(const std::filesystem::path& dir, const std::string& id) {
  const std::filesystem::path file = dir / ("table_" + id + ".tsv");
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open the thesis reference table");
  ReferenceTable t;
  t.id = id;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (first && line.rfind("# ", 0) == 0) {
      t.caption = line.substr(2);
      first = false;
      continue;
    }
    first = false;
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (;;) {
      const auto tab = line.find('\t', start);
      cells.push_back(
          line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
      if (tab == std::string::npos) break;
      start = tab + 1;
    }
    t.rows.push_back(std::move(cells));
  }
  if (t.rows.empty()) throw std::runtime_error(file.string() + ": no rows");
  return t;
}

std::pair<std::optional<double>, std::optional<double>> parse_plus_minus(const std::string& cell) {
  const std::string pm = "\u00b1";
  const auto at = cell.find(pm);
  if (at == std::string::npos) return {to_number(cell), std::nullopt};
  return {to_number(cell.substr(0, at)), to_number(cell.substr(at + pm.size()))};
}

std::filesystem::path default_reference_dir() {
  if (const char* env = std::getenv("TORSOBENCH_REFERENCE_DIR")) return env;
  return TORSOBENCH_REFERENCE_DIR;
}

}  // namespace tb::reports
