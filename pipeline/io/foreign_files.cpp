#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <sstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/layouts.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/yaml_util.hpp"

// The foreign files an import reads beside its frames: calibrations (OpenCV's, ROS camera_info,
// dataset v1's) and reference scans (OBJ, STL, PLY with an axis map and a unit). The layouts of
// the frames themselves are in layouts.cpp.
namespace tb::io {
namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& file) {
  const std::vector<unsigned char> bytes = read_file_bytes(file);
  return std::string(bytes.begin(), bytes.end());
}

// A single camera's intrinsics as both of a registered depth/colour pair.
Calibration registered(const Intrinsics& k, const fs::path& file) {
  Calibration c;
  c.depth = k;
  c.color = k;
  c.validate(file);
  return c;
}

// OpenCV's parser reports a malformed file by an exception of its own (cv::Exception, and
// std::length_error from its string handling), anywhere in the reading.
Calibration read_opencv_calibration(const fs::path& file) try {
  cv::FileStorage fsr(file.string(), cv::FileStorage::READ);
  if (!fsr.isOpened()) throw DatasetError(file, "not a readable OpenCV FileStorage file");
  cv::Mat K, D;
  fsr["camera_matrix"] >> K;
  fsr["distortion_coefficients"] >> D;
  if (K.rows != 3 || K.cols != 3) throw DatasetError(file, "camera_matrix: must be a 3 x 3 matrix");
  K.convertTo(K, CV_64F);
  Intrinsics k;
  k.fx = K.at<double>(0, 0);
  k.fy = K.at<double>(1, 1);
  k.cx = K.at<double>(0, 2);
  k.cy = K.at<double>(1, 2);
  if (!D.empty()) {
    D.convertTo(D, CV_64F);
    if (D.total() < 4 || D.total() > 5)
      throw DatasetError(file,
                         "distortion_coefficients: must hold 4 or 5 numbers (k1 k2 p1 p2 [k3])");
    for (std::size_t i = 0; i < D.total(); ++i) k.distortion[i] = D.at<double>(static_cast<int>(i));
  }
  int w = 0, h = 0;
  fsr["image_width"] >> w;
  fsr["image_height"] >> h;
  if (w <= 0 || h <= 0)
    throw DatasetError(file, "image_width / image_height: missing or not positive");
  k.width = w;
  k.height = h;
  return registered(k, file);
} catch (const DatasetError&) {
  throw;
} catch (const std::exception& e) {
  throw DatasetError(file, std::string("not a readable OpenCV FileStorage file: ") + e.what());
}

// ROS camera_info as YAML: camera_calibration_parsers' file (image_width, image_height,
// camera_matrix: {rows, cols, data}, distortion_coefficients: {data}) or a dumped message
// (width, height, K, D).
Calibration read_ros_calibration(const YAML::Node& root, const fs::path& file) {
  const bool parser_file = static_cast<bool>(root["camera_matrix"]);
  const auto list = [&](const YAML::Node& n, const std::string& key) {
    if (!n.IsSequence()) throw DatasetError(file, "'" + key + "' must be a list of numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i)
      v.push_back(as_finite_double(n[i], key + "[" + std::to_string(i) + "]", file));
    return v;
  };
  const std::vector<double> K =
      parser_file ? list(require_key(root["camera_matrix"], "data", file), "camera_matrix.data")
                  : list(require_key(root, "K", file), "K");
  if (K.size() != 9) throw DatasetError(file, "the camera matrix must hold 9 numbers");
  Intrinsics k;
  k.fx = K[0];
  k.fy = K[4];
  k.cx = K[2];
  k.cy = K[5];
  const YAML::Node d =
      parser_file ? (root["distortion_coefficients"] ? root["distortion_coefficients"]["data"]
                                                     : YAML::Node())
                  : root["D"];
  if (d) {
    const std::vector<double> D = list(d, parser_file ? "distortion_coefficients.data" : "D");
    if (D.size() > 5) throw DatasetError(file, "more than 5 distortion coefficients");
    for (std::size_t i = 0; i < D.size(); ++i) k.distortion[i] = D[i];
  }
  k.width = as_int(require_key(root, parser_file ? "image_width" : "width", file),
                   parser_file ? "image_width" : "width", file);
  k.height = as_int(require_key(root, parser_file ? "image_height" : "height", file),
                    parser_file ? "image_height" : "height", file);
  return registered(k, file);
}

// The axis map "x,-z,y": for each output axis, the input axis and its sign.
std::array<std::pair<int, float>, 3> parse_axes(const std::string& text, const fs::path& file) {
  const DatasetError bad(file, "--reference-axes '" + text +
                                   "': expected three of x, y, z, each once, optionally negated "
                                   "(e.g. x,-z,y)");
  std::array<std::pair<int, float>, 3> out{};
  std::istringstream s(text);
  std::string part;
  int k = 0;
  bool used[3] = {false, false, false};
  while (std::getline(s, part, ',')) {
    float sign = 1.0f;
    if (!part.empty() && (part[0] == '-' || part[0] == '+')) {
      sign = part[0] == '-' ? -1.0f : 1.0f;
      part.erase(0, 1);
    }
    const int axis = part == "x" ? 0 : part == "y" ? 1 : part == "z" ? 2 : -1;
    if (k >= 3 || axis < 0 || used[axis]) throw bad;
    used[axis] = true;
    out[static_cast<std::size_t>(k++)] = {axis, sign};
  }
  if (k != 3) throw bad;
  return out;
}

Mesh read_obj(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw DatasetError(file, "cannot be read");
  Mesh m;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    const auto bad = [&](const std::string& what) {
      return DatasetError(file, "line " + std::to_string(n) + ": " + what);
    };
    if (tag == "v") {
      double x = 0, y = 0, z = 0;
      if (!(s >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw bad("a vertex needs three finite coordinates");
      m.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string corner;
      while (s >> corner) {
        const std::string head = corner.substr(0, corner.find('/'));
        double v = 0.0;
        if (!parse_number(head, v) || v != std::floor(v) || v == 0.0)
          throw bad("a face index '" + corner + "' is not a vertex number");
        if (std::abs(v) > static_cast<double>(m.vertices.size()))
          throw bad("a face refers to vertex " + head + ", which is not defined before it");
        // 1-based, or negative: counted back from the last vertex so far.
        const long i = v > 0 ? static_cast<long>(v) - 1
                             : static_cast<long>(m.vertices.size()) + static_cast<long>(v);
        idx.push_back(static_cast<int>(i));
      }
      if (idx.size() < 3) throw bad("a face needs at least three corners");
      for (std::size_t k = 1; k + 1 < idx.size(); ++k)
        m.faces.emplace_back(idx[0], idx[k], idx[k + 1]);
    }
  }
  if (m.vertices.empty()) throw DatasetError(file, "has no vertices");
  return m;
}

Mesh read_stl(const fs::path& file) {
  const std::string bytes = read_text(file);
  std::vector<Eigen::Vector3f> corners;
  const bool ascii = bytes.rfind("solid", 0) == 0 && bytes.find("facet") != std::string::npos;
  if (ascii) {
    std::istringstream s(bytes);
    std::string word;
    while (s >> word) {
      if (word != "vertex") continue;
      double x = 0, y = 0, z = 0;
      if (!(s >> x >> y >> z)) throw DatasetError(file, "a vertex needs three coordinates");
      corners.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  } else {
    if (bytes.size() < 84) throw DatasetError(file, "too short for a binary STL");
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() < 84 + static_cast<std::size_t>(n) * 50)
      throw DatasetError(file, "declares " + std::to_string(n) + " triangles but holds fewer");
    for (std::uint32_t t = 0; t < n; ++t) {
      const char* p = bytes.data() + 84 + static_cast<std::size_t>(t) * 50 + 12;
      for (int c = 0; c < 3; ++c) {
        float v[3];
        std::memcpy(v, p + 12 * c, 12);
        corners.emplace_back(v[0], v[1], v[2]);
      }
    }
  }
  if (corners.empty() || corners.size() % 3 != 0) throw DatasetError(file, "holds no triangles");
  // Corners shared by triangles are one vertex (STL repeats them).
  Mesh m;
  std::map<std::array<float, 3>, int> index;
  std::array<int, 3> tri{};
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const std::array<float, 3> key = {corners[i].x(), corners[i].y(), corners[i].z()};
    auto [it, fresh] = index.emplace(key, static_cast<int>(m.vertices.size()));
    if (fresh) m.vertices.push_back(corners[i]);
    tri[i % 3] = it->second;
    if (i % 3 == 2) m.faces.emplace_back(tri[0], tri[1], tri[2]);
  }
  return m;
}

}  // namespace

Mesh read_reference_scan(const fs::path& file, const ReferenceImport& o) {
  if (!(o.unit_mm > 0.0) || !std::isfinite(o.unit_mm))
    throw DatasetError(file, "--reference-unit-mm must be a positive number");
  const auto axes = parse_axes(o.axes, file);
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  Mesh m = ext == ".obj"   ? read_obj(file)
           : ext == ".stl" ? read_stl(file)
           : ext == ".ply" ? read_ply(file)
                           : throw DatasetError(file, "is not an OBJ, STL or PLY file");
  for (auto& v : m.vertices) {
    const Eigen::Vector3f in = v;
    for (std::size_t k = 0; k < 3; ++k)
      v[static_cast<long>(k)] = axes[k].second * in[axes[k].first] * static_cast<float>(o.unit_mm);
  }
  m.normals.clear();  // recomputed where needed; the axis map may have mirrored them
  return m;
}

Calibration read_any_calibration(const fs::path& file) {
  const std::string text = read_text(file);
  if (file.extension() == ".xml" || text.rfind("%YAML", 0) == 0 ||
      text.find("opencv-matrix") != std::string::npos) {
    return read_opencv_calibration(file);
  }
  const YAML::Node root = load_yaml_file(file);
  if (!root.IsMap()) throw DatasetError(file, "not a calibration (a YAML map was expected)");
  if (root["depth"] && root["T_color_depth"]) return read_calibration(file);
  if (root["camera_matrix"] || root["K"]) {
    try {
      return read_ros_calibration(root, file);
    } catch (const YAML::Exception& e) {  // a map where a scalar is, or the other way round
      throw DatasetError(file, std::string("not a ROS camera_info file: ") + e.what());
    }
  }
  throw DatasetError(file,
                     "not a calibration torsobench knows: expected dataset v1's (depth, color, "
                     "T_color_depth), OpenCV's (camera_matrix, distortion_coefficients) or ROS "
                     "camera_info's (camera_matrix or K)");
}

}  // namespace tb::io
