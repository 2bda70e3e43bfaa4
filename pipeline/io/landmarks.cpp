#include "pipeline/io/landmarks.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <cmath>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::io {

namespace {

constexpr double kMinSpreadOffLineMm = 5.0;

}  // namespace

Landmarks read_landmarks(const std::filesystem::path& file) {
  const YAML::Node root = load_yaml_file(file);
  if (!root.IsMap()) throw DatasetError(file, "is not a YAML map (frame, reference, frontal)");
  reject_unknown_keys(root, {"frame", "reference", "frontal"}, file, "");
  Landmarks out;
  if (root["frame"]) out.frame = as_frame_id(root["frame"], "frame", file);
  const YAML::Node ref = require_key(root, "reference", file);
  const YAML::Node px = require_key(root, "frontal", file);
  if (!ref.IsMap()) throw DatasetError(file, "reference: expected a map of name: [x, y, z]");
  if (!px.IsMap()) throw DatasetError(file, "frontal: expected a map of name: [column, row]");
  for (const auto& entry : ref) {
    const std::string name = entry.first.Scalar();
    const std::vector<double> p = as_double_list(entry.second, "reference." + name, file, 3);
    if (!px[name]) continue;
    const std::vector<double> q = as_double_list(px[name], "frontal." + name, file, 2);
    out.names.push_back(name);
    out.reference.emplace_back(p[0], p[1], p[2]);
    out.pixels.emplace_back(q[0], q[1]);
  }
  if (out.names.size() < 3) {
    throw DatasetError(file, "names " + std::to_string(out.names.size()) +
                                 " landmark(s) in both reference and frontal: at least 3 are "
                                 "needed");
  }
  // The spread off the best line: the second singular value of the centred points.
  Eigen::MatrixXd m(static_cast<Eigen::Index>(out.reference.size()), 3);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : out.reference) mean += p;
  mean /= static_cast<double>(out.reference.size());
  for (std::size_t i = 0; i < out.reference.size(); ++i)
    m.row(static_cast<Eigen::Index>(i)) = (out.reference[i] - mean).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const double off_line =
      svd.singularValues()(1) / std::sqrt(static_cast<double>(out.reference.size()));
  if (!(off_line >= kMinSpreadOffLineMm)) {
    throw DatasetError(file,
                       "the reference landmarks lie (within 5 mm) on one line: they fix "
                       "no rotation about it");
  }
  return out;
}

}  // namespace tb::io
