#include "pipeline/io/yaml_util.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <unordered_map>

namespace tb::io {
namespace {

std::string qualified(const std::string& context, const std::string& key) {
  return context.empty() ? key : context + "." + key;
}

std::string at_line(const YAML::Node& n) {
  return n.Mark().is_null() ? std::string() : " at line " + std::to_string(n.Mark().line + 1);
}

// yaml-cpp accepts keys that are lists or maps and keeps both entries of a duplicated key (a
// lookup then finds the first): neither is a configuration anyone meant, so both are errors.
// The depth bound keeps a pathological nesting from exhausting the stack of a later walk, and the
// node budget keeps aliases that refer to aliases ("billion laughs") from expanding without end.
void check_tree(const YAML::Node& n, const std::filesystem::path& file, int depth,
                std::size_t& budget) {
  if (budget-- == 0) {
    throw DatasetError(file, "malformed YAML: more than " + std::to_string(kMaxYamlNodes) +
                                 " values once aliases are expanded");
  }
  if (depth > kMaxYamlDepth) {
    throw DatasetError(file, "malformed YAML" + at_line(n) + ": nested deeper than " +
                                 std::to_string(kMaxYamlDepth) + " levels");
  }
  if (n.IsSequence()) {
    for (const auto& item : n) check_tree(item, file, depth + 1, budget);
  } else if (n.IsMap()) {
    std::unordered_map<std::string, int> seen;  // key -> its line
    for (const auto& entry : n) {
      if (!entry.first.IsScalar()) {
        throw DatasetError(file, "malformed YAML" + at_line(entry.first) +
                                     ": a key must be a plain value, not a list or a mapping");
      }
      const std::string& key = entry.first.Scalar();
      const auto [it, fresh] = seen.emplace(key, entry.first.Mark().line + 1);
      if (!fresh) {
        throw DatasetError(file, "duplicate key '" + key + "'" + at_line(entry.first) +
                                     " (first at line " + std::to_string(it->second) + ")");
      }
      check_tree(entry.second, file, depth + 1, budget);
    }
  }
}

}  // namespace

std::string errno_text() {
  // After a failed stream write errno holds the system's reason (ENOSPC, EFBIG, EIO); a stream
  // may also fail without one.
  return errno != 0 ? std::strerror(errno) : "I/O error";
}

YAML::Node load_yaml_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw DatasetError(file, "file is missing");
  }
  const auto size = std::filesystem::file_size(file, ec);
  if (!ec && size > kMaxYamlBytes) {
    throw DatasetError(file, "YAML file is " + std::to_string(size) + " bytes, more than the " +
                                 std::to_string(kMaxYamlBytes) + "-byte limit");
  }
  try {
    YAML::Node root = YAML::LoadFile(file.string());
    if (!root.IsMap()) {
      throw DatasetError(file, "malformed YAML: the document is not a mapping of keys to values");
    }
    std::size_t budget = kMaxYamlNodes;
    check_tree(root, file, 0, budget);
    return root;
  } catch (const YAML::ParserException& e) {
    throw DatasetError(file, "malformed YAML at line " + std::to_string(e.mark.line + 1) +
                                 ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::BadFile&) {
    throw DatasetError(file, "cannot be read");
  } catch (const YAML::Exception& e) {
    throw DatasetError(file, std::string("malformed YAML: ") + e.what());
  }
}

YAML::Node require_key(const YAML::Node& map, const std::string& key,
                       const std::filesystem::path& file, const std::string& context) {
  if (!map.IsMap()) {
    throw DatasetError(
        file, "'" + (context.empty() ? std::string("document") : context) + "' must be a mapping");
  }
  YAML::Node node = map[key];
  if (!node.IsDefined() || node.IsNull()) {
    throw DatasetError(file, "missing required key '" + qualified(context, key) + "'");
  }
  return node;
}

double as_finite_double(const YAML::Node& node, const std::string& key,
                        const std::filesystem::path& file) {
  if (!node.IsScalar()) throw DatasetError(file, "'" + key + "' must be a number");
  const std::string text = node.Scalar();
  double value = 0.0;
  if (!parse_number(text, value)) {
    // YAML spells infinities and NaN as .inf / .nan; std::stod does not read those.
    std::string lower = text;
    std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
    if (lower.find("inf") != std::string::npos || lower.find("nan") != std::string::npos) {
      throw DatasetError(file, "'" + key + "' is not a finite number (" + text + ")");
    }
    throw DatasetError(file, "'" + key + "' must be a number, got '" + text + "'");
  }
  if (!std::isfinite(value)) {
    throw DatasetError(file, "'" + key + "' is not a finite number (" + text + ")");
  }
  return value;
}

int as_int(const YAML::Node& node, const std::string& key, const std::filesystem::path& file) {
  const double v = as_finite_double(node, key, file);
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    throw DatasetError(file, "'" + key + "' must be a whole number, got " + node.Scalar());
  }
  return static_cast<int>(v);
}

std::string as_string(const YAML::Node& node, const std::string& key,
                      const std::filesystem::path& file) {
  if (!node.IsScalar()) throw DatasetError(file, "'" + key + "' must be a text value");
  return node.Scalar();
}

bool parse_number(const std::string& text, double& value) {
  try {
    std::size_t used = 0;
    value = std::stod(text, &used);
    return used == text.size();
  } catch (const std::exception&) {
    return false;
  }
}

bool parse_frame_id(const std::string& text, std::int64_t& value) {
  if (text.empty() || text.size() > 18) return false;
  std::int64_t v = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  value = v;
  return true;
}

std::int64_t as_frame_id(const YAML::Node& node, const std::string& key,
                         const std::filesystem::path& file) {
  if (!node.IsScalar()) throw DatasetError(file, "'" + key + "' must be a frame id");
  std::int64_t id = 0;
  if (!parse_frame_id(node.Scalar(), id)) {
    throw DatasetError(
        file, "'" + key + "' must be a frame id (digits only), got '" + node.Scalar() + "'");
  }
  return id;
}

std::vector<double> as_double_list(const YAML::Node& node, const std::string& key,
                                   const std::filesystem::path& file, std::size_t expected_size) {
  if (!node.IsSequence() || node.size() != expected_size) {
    throw DatasetError(
        file, "'" + key + "' must be a list of " + std::to_string(expected_size) + " numbers");
  }
  std::vector<double> out;
  out.reserve(expected_size);
  for (std::size_t i = 0; i < node.size(); ++i) {
    out.push_back(as_finite_double(node[i], key + "[" + std::to_string(i) + "]", file));
  }
  return out;
}

void reject_unknown_keys(const YAML::Node& map, const std::vector<std::string>& allowed,
                         const std::filesystem::path& file, const std::string& context) {
  if (!map.IsMap()) return;
  for (const auto& entry : map) {
    const std::string key = entry.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw DatasetError(
          file, "unknown key '" + qualified(context, key) + "' (expected one of: " + list + ")");
    }
  }
}

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  errno = 0;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw DatasetError(file, "cannot be opened for writing: " + errno_text());
  out << text;
  out.close();
  if (!out) throw DatasetError(file, "write failed: " + errno_text());
}

std::string read_text_file(const std::filesystem::path& file) {
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DatasetError(file, "cannot be opened: " + errno_text());
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace tb::io

#include <charconv>

namespace tb::io {
namespace {
template <typename T>
std::string shortest_text(T v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}
}  // namespace

std::string shortest(double v) { return shortest_text(v); }
std::string shortest(float v) { return shortest_text(v); }
std::string yaml_quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace tb::io
