#include "pipeline/io/ply.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/yaml_util.hpp"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the binary PLY writer assumes a little-endian host");

namespace tb::io {
namespace {

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool parse_type(const std::string& s, Type& t) {
  static const std::pair<const char*, Type> kNames[] = {
      {"char", Type::Int8},      {"int8", Type::Int8},       {"uchar", Type::UInt8},
      {"uint8", Type::UInt8},    {"short", Type::Int16},     {"int16", Type::Int16},
      {"ushort", Type::UInt16},  {"uint16", Type::UInt16},   {"int", Type::Int32},
      {"int32", Type::Int32},    {"uint", Type::UInt32},     {"uint32", Type::UInt32},
      {"float", Type::Float32},  {"float32", Type::Float32}, {"double", Type::Float64},
      {"float64", Type::Float64}};
  for (const auto& [name, type] : kNames) {
    if (s == name) {
      t = type;
      return true;
    }
  }
  return false;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::Int8:
    case Type::UInt8:
      return 1;
    case Type::Int16:
    case Type::UInt16:
      return 2;
    case Type::Int32:
    case Type::UInt32:
    case Type::Float32:
      return 4;
    case Type::Float64:
      return 8;
  }
  return 0;
}

const char* type_name(Type t) {
  switch (t) {
    case Type::Int8:
      return "char";
    case Type::UInt8:
      return "uchar";
    case Type::Int16:
      return "short";
    case Type::UInt16:
      return "ushort";
    case Type::Int32:
      return "int";
    case Type::UInt32:
      return "uint";
    case Type::Float32:
      return "float";
    case Type::Float64:
      return "double";
  }
  return "?";
}

// Whole numbers as integers (counts, indices), anything else in its shortest form.
std::string number_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e18) return std::to_string(static_cast<long long>(v));
  return shortest(v);
}

bool is_integer(Type t) { return t != Type::Float32 && t != Type::Float64; }

std::pair<double, double> integer_range(Type t) {
  switch (t) {
    case Type::Int8:
      return {-128.0, 127.0};
    case Type::UInt8:
      return {0.0, 255.0};
    case Type::Int16:
      return {-32768.0, 32767.0};
    case Type::UInt16:
      return {0.0, 65535.0};
    case Type::Int32:
      return {-2147483648.0, 2147483647.0};
    default:
      return {0.0, 4294967295.0};
  }
}

struct Property {
  std::string name;
  Type type = Type::Float32;
  bool is_list = false;
  Type count_type = Type::UInt8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

enum class Encoding { Ascii, BinaryLE, BinaryBE };

// Reads values one at a time from the body of a PLY file, ASCII or binary.
class BodyReader {
 public:
  BodyReader(const std::vector<unsigned char>& bytes, std::size_t offset, Encoding enc,
             const std::filesystem::path& file)
      : b_(bytes), pos_(offset), enc_(enc), file_(file) {}

  // Bytes (binary) or characters (ASCII) left after the read position.
  std::size_t remaining() const { return b_.size() - std::min(b_.size(), pos_); }
  bool ascii() const { return enc_ == Encoding::Ascii; }

  double read(Type t) {
    if (enc_ == Encoding::Ascii) return read_ascii(t);
    const std::size_t n = type_size(t);
    if (pos_ + n > b_.size()) throw DatasetError(file_, "PLY data is truncated");
    unsigned char tmp[8];
    std::memcpy(tmp, b_.data() + pos_, n);
    pos_ += n;
    if (enc_ == Encoding::BinaryBE) std::reverse(tmp, tmp + n);
    switch (t) {
      case Type::Int8: {
        std::int8_t v;
        std::memcpy(&v, tmp, 1);
        return v;
      }
      case Type::UInt8:
        return tmp[0];
      case Type::Int16: {
        std::int16_t v;
        std::memcpy(&v, tmp, 2);
        return v;
      }
      case Type::UInt16: {
        std::uint16_t v;
        std::memcpy(&v, tmp, 2);
        return v;
      }
      case Type::Int32: {
        std::int32_t v;
        std::memcpy(&v, tmp, 4);
        return v;
      }
      case Type::UInt32: {
        std::uint32_t v;
        std::memcpy(&v, tmp, 4);
        return v;
      }
      case Type::Float32: {
        float v;
        std::memcpy(&v, tmp, 4);
        return static_cast<double>(v);
      }
      case Type::Float64: {
        double v;
        std::memcpy(&v, tmp, 8);
        return v;
      }
    }
    return 0.0;
  }

 private:
  double read_ascii(Type t) {
    while (pos_ < b_.size() && std::isspace(b_[pos_])) ++pos_;
    if (pos_ >= b_.size()) throw DatasetError(file_, "PLY data is truncated");
    const std::size_t start = pos_;
    while (pos_ < b_.size() && !std::isspace(b_[pos_])) ++pos_;
    const std::string token(reinterpret_cast<const char*>(b_.data() + start), pos_ - start);
    double v = 0.0;
    if (!parse_number(token, v))
      throw DatasetError(file_, "malformed PLY: '" + token + "' is not a number");
    // Binary values hold their type by construction; ASCII text must be checked against it.
    if (is_integer(t)) {
      const auto [lo, hi] = integer_range(t);
      if (!(v == std::floor(v)) || v < lo || v > hi) {
        throw DatasetError(file_, "malformed PLY: '" + token + "' is not of type " + type_name(t) +
                                      " (a whole number in [" + shortest(lo) + ", " + shortest(hi) +
                                      "])");
      }
    }
    return v;
  }

  const std::vector<unsigned char>& b_;
  std::size_t pos_;
  Encoding enc_;
  const std::filesystem::path& file_;
};

struct Header {
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;
};

Header parse_header(const std::vector<unsigned char>& bytes, const std::filesystem::path& file) {
  if (bytes.empty()) throw DatasetError(file, "PLY file is empty");
  if (bytes.size() < 4 || std::memcmp(bytes.data(), "ply", 3) != 0 ||
      (bytes[3] != '\n' && bytes[3] != '\r')) {
    throw DatasetError(file, "malformed PLY: does not start with 'ply'");
  }
  static const char kEnd[] = "end_header";
  const auto it = std::search(bytes.begin(), bytes.end(), kEnd, kEnd + 10);
  if (it == bytes.end()) throw DatasetError(file, "malformed PLY: no end_header line");
  std::size_t body = static_cast<std::size_t>(it - bytes.begin()) + 10;
  if (body < bytes.size() && bytes[body] == '\r') ++body;
  if (body < bytes.size() && bytes[body] == '\n') ++body;
  std::istringstream text(std::string(bytes.begin(), it));
  Header h;
  h.body_offset = body;
  std::string line;
  bool have_format = false;
  int line_no = 0;
  std::set<std::string> singular, names;  // vertex/face elements seen; the last one's properties
  while (std::getline(text, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    const std::string where = "malformed PLY header line " + std::to_string(line_no) + ": ";
    if (word.empty() || word == "ply" || word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      std::string fmt, version;
      ls >> fmt >> version;
      if (fmt == "ascii")
        h.encoding = Encoding::Ascii;
      else if (fmt == "binary_little_endian")
        h.encoding = Encoding::BinaryLE;
      else if (fmt == "binary_big_endian")
        h.encoding = Encoding::BinaryBE;
      else
        throw DatasetError(file, where + "unknown format '" + fmt + "'");
      have_format = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ls >> e.name >> count;
      if (e.name.empty() || !ls || count < 0) throw DatasetError(file, where + "bad element line");
      e.count = static_cast<std::size_t>(count);
      if ((e.name == "vertex" || e.name == "face") && !singular.insert(e.name).second) {
        throw DatasetError(file, where + "a second '" + e.name + "' element");
      }
      h.elements.push_back(e);
      names.clear();
    } else if (word == "property") {
      if (h.elements.empty()) throw DatasetError(file, where + "property before any element");
      Property p;
      std::string t1;
      ls >> t1;
      if (t1 == "list") {
        std::string tc, tv;
        ls >> tc >> tv >> p.name;
        p.is_list = true;
        if (!parse_type(tc, p.count_type) || !parse_type(tv, p.type)) {
          throw DatasetError(file, where + "unknown list property type");
        }
        if (!is_integer(p.count_type)) {
          throw DatasetError(file, where + "list count type '" + tc + "' is not an integer type");
        }
      } else {
        ls >> p.name;
        if (!parse_type(t1, p.type)) throw DatasetError(file, where + "unknown type '" + t1 + "'");
      }
      if (p.name.empty()) throw DatasetError(file, where + "property without a name");
      Element& owner = h.elements.back();
      if (!names.insert(p.name).second) {
        throw DatasetError(
            file, where + "element '" + owner.name + "' declares property '" + p.name + "' twice");
      }
      owner.properties.push_back(p);
    } else {
      throw DatasetError(file, where + "unexpected keyword '" + word + "'");
    }
  }
  if (!have_format) throw DatasetError(file, "malformed PLY: no format line");
  return h;
}

int find_property(const Element& e, const std::string& name) {
  for (std::size_t i = 0; i < e.properties.size(); ++i) {
    if (e.properties[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool is_color_or_position(const std::string& n) {
  static const char* kKnown[] = {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue", "alpha"};
  return std::any_of(std::begin(kKnown), std::end(kKnown), [&](const char* k) { return n == k; });
}

// A list's count: a whole number (the count type is an integer type), not negative, and
// bounded by what is left of the file.
std::size_t read_list_count(BodyReader& r, const Property& prop, const Element& e,
                            std::size_t record, const std::filesystem::path& file) {
  const double n = r.read(prop.count_type);
  // Binary entries take their type's bytes; ASCII ones at least a digit and a separator.
  const double room =
      r.ascii() ? (static_cast<double>(r.remaining()) + 1.0) / 2.0
                : static_cast<double>(r.remaining()) / static_cast<double>(type_size(prop.type));
  if (n < 0 || n > room) {
    throw DatasetError(
        file, "malformed PLY: " + e.name + " " + std::to_string(record) + ": list '" + prop.name +
                  "' has count " + number_text(n) +
                  (n < 0 ? " (negative)" : ", more than the rest of the file holds"));
  }
  return static_cast<std::size_t>(n);
}

void skip_list(BodyReader& r, const Property& prop, const Element& e, std::size_t record,
               const std::filesystem::path& file) {
  const std::size_t n = read_list_count(r, prop, e, record, file);
  for (std::size_t k = 0; k < n; ++k) r.read(prop.type);
}

// Values kept as float: a finite double beyond float's range would become infinite in the cast.
float to_float(double v, const Element& e, std::size_t record, const Property& prop,
               const std::filesystem::path& file) {
  if (std::isfinite(v) && std::abs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
    throw DatasetError(file, "malformed PLY: " + e.name + " " + std::to_string(record) +
                                 " property '" + prop.name + "': " + shortest(v) +
                                 " is outside the float range");
  }
  return static_cast<float>(v);
}

std::uint8_t to_color(double v, const Element& e, std::size_t record, const Property& prop,
                      const std::filesystem::path& file) {
  if (!(v >= 0.0 && v <= 255.0)) {
    throw DatasetError(file, "malformed PLY: " + e.name + " " + std::to_string(record) +
                                 " property '" + prop.name + "': colour " + shortest(v) +
                                 " is outside [0, 255]");
  }
  return static_cast<std::uint8_t>(std::lround(v));
}

void read_vertices(BodyReader& r, const Element& e, Mesh& m, const std::filesystem::path& file) {
  const int ix = find_property(e, "x"), iy = find_property(e, "y"), iz = find_property(e, "z");
  if (ix < 0 || iy < 0 || iz < 0) {
    throw DatasetError(file, "malformed PLY: vertex element lacks x, y or z");
  }
  for (const Property& prop : e.properties) {
    if (prop.is_list && is_color_or_position(prop.name)) {
      throw DatasetError(file, "malformed PLY: vertex property '" + prop.name +
                                   "' is a list; a scalar is expected");
    }
  }
  const int inx = find_property(e, "nx"), iny = find_property(e, "ny"),
            inz = find_property(e, "nz");
  const int ir = find_property(e, "red"), ig = find_property(e, "green"),
            ib = find_property(e, "blue");
  const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
  const bool colors = ir >= 0 && ig >= 0 && ib >= 0;
  std::vector<int> scalar_props;
  for (std::size_t i = 0; i < e.properties.size(); ++i) {
    if (!e.properties[i].is_list && !is_color_or_position(e.properties[i].name)) {
      scalar_props.push_back(static_cast<int>(i));
      m.scalars.push_back({e.properties[i].name, {}});
    }
  }
  m.vertices.resize(e.count);
  if (normals) m.normals.resize(e.count);
  if (colors) m.colors.resize(e.count);
  for (auto& s : m.scalars) s.values.resize(e.count);
  std::vector<double> values(e.properties.size());
  const auto prop_at = [&](int i) -> const Property& {
    return e.properties[static_cast<std::size_t>(i)];
  };
  const auto value_at = [&](int i) { return values[static_cast<std::size_t>(i)]; };
  for (std::size_t v = 0; v < e.count; ++v) {
    for (std::size_t p = 0; p < e.properties.size(); ++p) {
      const Property& prop = e.properties[p];
      if (prop.is_list) {
        skip_list(r, prop, e, v, file);
        values[p] = 0.0;
      } else {
        values[p] = r.read(prop.type);
      }
    }
    const Eigen::Vector3f pos(to_float(value_at(ix), e, v, prop_at(ix), file),
                              to_float(value_at(iy), e, v, prop_at(iy), file),
                              to_float(value_at(iz), e, v, prop_at(iz), file));
    if (!pos.allFinite()) {
      throw DatasetError(file, "vertex " + std::to_string(v) + " has a non-finite coordinate");
    }
    m.vertices[v] = pos;
    if (normals) {
      m.normals[v] = Eigen::Vector3f(to_float(value_at(inx), e, v, prop_at(inx), file),
                                     to_float(value_at(iny), e, v, prop_at(iny), file),
                                     to_float(value_at(inz), e, v, prop_at(inz), file));
    }
    if (colors) {
      m.colors[v] = {to_color(value_at(ir), e, v, prop_at(ir), file),
                     to_color(value_at(ig), e, v, prop_at(ig), file),
                     to_color(value_at(ib), e, v, prop_at(ib), file)};
    }
    for (std::size_t s = 0; s < scalar_props.size(); ++s) {
      m.scalars[s].values[v] =
          to_float(value_at(scalar_props[s]), e, v, prop_at(scalar_props[s]), file);
    }
  }
}

void read_faces(BodyReader& r, const Element& e, Mesh& m, const std::filesystem::path& file) {
  int list_index = find_property(e, "vertex_indices");
  if (list_index < 0) list_index = find_property(e, "vertex_index");
  if (list_index < 0 || !e.properties[static_cast<std::size_t>(list_index)].is_list) {
    throw DatasetError(file, "malformed PLY: face element lacks a vertex_indices list");
  }
  m.faces.reserve(e.count);
  const auto nverts = static_cast<double>(m.vertices.size());
  std::vector<int> poly;
  for (std::size_t f = 0; f < e.count; ++f) {
    for (std::size_t p = 0; p < e.properties.size(); ++p) {
      const Property& prop = e.properties[p];
      if (!prop.is_list) {
        r.read(prop.type);
        continue;
      }
      if (static_cast<int>(p) != list_index) {
        skip_list(r, prop, e, f, file);
        continue;
      }
      const std::size_t n = read_list_count(r, prop, e, f, file);
      if (n > 1000)
        throw DatasetError(file, "malformed PLY: face " + std::to_string(f) + " has " +
                                     std::to_string(n) + " vertices (at most 1000)");
      poly.clear();
      for (std::size_t k = 0; k < n; ++k) {
        const double idx = r.read(prop.type);
        if (!(idx == std::floor(idx)) || idx < 0 || idx >= nverts) {
          throw DatasetError(file, "face " + std::to_string(f) + " refers to vertex " +
                                       number_text(idx) + ", but the vertex indices are 0.." +
                                       std::to_string(m.vertices.size() - 1));
        }
        poly.push_back(static_cast<int>(idx));
      }
      if (poly.size() < 3 && !poly.empty()) {
        throw DatasetError(
            file, "malformed PLY: face " + std::to_string(f) + " has fewer than 3 vertices");
      }
      for (std::size_t k = 2; k < poly.size(); ++k)
        m.faces.emplace_back(poly[0], poly[k - 1], poly[k]);
    }
  }
}

void skip_element(BodyReader& r, const Element& e, const std::filesystem::path& file) {
  for (std::size_t i = 0; i < e.count; ++i) {
    for (const Property& prop : e.properties) {
      if (prop.is_list) {
        skip_list(r, prop, e, i, file);
      } else {
        r.read(prop.type);
      }
    }
  }
}

}  // namespace

namespace {

// The declared counts must fit the file before anything is allocated for them: a record takes
// at least its scalars' bytes (binary) or two characters per property (ASCII: a digit and a
// separator). A header claiming billions of vertices is refused here instead of ending in
// std::bad_alloc.
void check_declared_counts(const Header& h, std::size_t body_bytes,
                           const std::filesystem::path& file) {
  long double need = 0.0L;
  for (const Element& e : h.elements) {
    std::size_t per = 0;
    for (const Property& p : e.properties) {
      per += h.encoding == Encoding::Ascii ? 2 : type_size(p.is_list ? p.count_type : p.type);
    }
    if (per == 0 && e.count > 0) {
      throw DatasetError(file, "malformed PLY: element '" + e.name + "' declares " +
                                   std::to_string(e.count) + " records but no properties");
    }
    need += static_cast<long double>(e.count) * static_cast<long double>(per);
    if (need > static_cast<long double>(body_bytes)) {
      throw DatasetError(file, "truncated PLY: element '" + e.name + "' declares " +
                                   std::to_string(e.count) + " records, more than the " +
                                   std::to_string(body_bytes) + " bytes after the header can hold");
    }
  }
}

}  // namespace

Mesh read_ply(const std::filesystem::path& file) { return parse_ply(read_file_bytes(file), file); }

Mesh parse_ply(const std::vector<unsigned char>& bytes, const std::filesystem::path& file) {
  const Header h = parse_header(bytes, file);
  check_declared_counts(h, bytes.size() - std::min(bytes.size(), h.body_offset), file);
  BodyReader reader(bytes, h.body_offset, h.encoding, file);
  Mesh m;
  bool have_vertices = false;
  for (const Element& e : h.elements) {
    if (e.name == "vertex") {
      read_vertices(reader, e, m, file);
      have_vertices = true;
    } else if (e.name == "face") {
      if (!have_vertices) throw DatasetError(file, "malformed PLY: faces come before vertices");
      read_faces(reader, e, m, file);
    } else {
      skip_element(reader, e, file);
    }
  }
  if (!have_vertices) throw DatasetError(file, "malformed PLY: no vertex element");
  if (m.vertices.empty()) throw DatasetError(file, "PLY holds no points (empty)");
  return m;
}

void write_ply(const std::filesystem::path& file, const Mesh& m, PlyFormat format) {
  const std::size_t n = m.vertices.size();
  const bool normals = m.normals.size() == n && n > 0;
  const bool colors = m.colors.size() == n && n > 0;
  for (const auto& s : m.scalars) {
    if (s.values.size() != n)
      throw DatasetError(file, "scalar field '" + s.name + "' has the wrong size");
  }
  std::ostringstream out;
  out << "ply\nformat " << (format == PlyFormat::Ascii ? "ascii" : "binary_little_endian")
      << " 1.0\ncomment torsobench (millimetres)\nelement vertex " << n
      << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& s : m.scalars) out << "property float " << s.name << "\n";
  if (!m.faces.empty())
    out << "element face " << m.faces.size() << "\nproperty list uchar int vertex_indices\n";
  out << "end_header\n";
  std::string body = out.str();
  if (format == PlyFormat::Ascii) {
    std::ostringstream a;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& p = m.vertices[i];
      a << shortest(p.x()) << ' ' << shortest(p.y()) << ' ' << shortest(p.z());
      if (normals)
        a << ' ' << shortest(m.normals[i].x()) << ' ' << shortest(m.normals[i].y()) << ' '
          << shortest(m.normals[i].z());
      if (colors)
        a << ' ' << int{m.colors[i][0]} << ' ' << int{m.colors[i][1]} << ' ' << int{m.colors[i][2]};
      for (const auto& s : m.scalars) a << ' ' << shortest(s.values[i]);
      a << '\n';
    }
    for (const auto& f : m.faces) a << "3 " << f.x() << ' ' << f.y() << ' ' << f.z() << '\n';
    body += a.str();
  } else {
    auto put = [&body](const void* p, std::size_t size) {
      body.append(static_cast<const char*>(p), size);
    };
    body.reserve(body.size() +
                 n * (12 + (normals ? 12 : 0) + (colors ? 3 : 0) + 4 * m.scalars.size()) +
                 m.faces.size() * 13);
    for (std::size_t i = 0; i < n; ++i) {
      put(m.vertices[i].data(), 12);
      if (normals) put(m.normals[i].data(), 12);
      if (colors) put(m.colors[i].data(), 3);
      for (const auto& s : m.scalars) put(&s.values[i], 4);
    }
    for (const auto& f : m.faces) {
      const std::uint8_t three = 3;
      put(&three, 1);
      put(f.data(), 12);
    }
  }
  write_text_file(file, body);
}

}  // namespace tb::io
