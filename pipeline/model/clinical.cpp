#include "pipeline/model/clinical.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cstdlib>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::model {
namespace {

Eigen::Vector3d point(const YAML::Node& n, const std::string& key,
                      const std::filesystem::path& file) {
  const std::vector<double> v = io::as_double_list(n, key, file, 3);
  return {v[0], v[1], v[2]};
}

double asymmetry(const std::array<double, 2>& v) {
  const double mean = 0.5 * (v[0] + v[1]);
  return mean > 0.0 ? 100.0 * (v[0] - v[1]) / mean : 0.0;
}

void derived(ClinicalMeasures& m, const BreastsTruth& t) {
  m.asymmetry_pct = asymmetry(m.volume_mm3);
  m.inter_nipple_mm = (m.nipple[0] - m.nipple[1]).norm();
  for (std::size_t s = 0; s < 2; ++s)
    m.notch_to_nipple_mm[s] = (m.nipple[s] - t.sternal_notch).norm();
}

}  // namespace

BreastsTruth read_breasts_truth(const std::filesystem::path& file) {
  const YAML::Node root = io::load_yaml_file(file);
  if (!root.IsMap()) throw io::DatasetError(file, "is not a YAML map");
  io::reject_unknown_keys(root, {"up", "sternal_notch", "left", "right"}, file, "");
  BreastsTruth t;
  t.up = point(io::require_key(root, "up", file), "up", file);
  if (!(t.up.norm() > 0.0)) throw io::DatasetError(file, "up: a zero vector");
  t.up.normalize();
  t.sternal_notch = point(io::require_key(root, "sternal_notch", file), "sternal_notch", file);
  for (std::size_t s = 0; s < 2; ++s) {
    const std::string key = s == 0 ? "left" : "right";
    const YAML::Node n = io::require_key(root, key, file);
    io::reject_unknown_keys(n, {"volume_mm3", "nipple", "fold_height_mm", "treatment", "base"},
                            file, key);
    BreastsTruth::Side& side = t.sides[s];
    side.volume_mm3 = io::as_finite_double(io::require_key(n, "volume_mm3", file, key),
                                           key + ".volume_mm3", file);
    side.nipple = point(io::require_key(n, "nipple", file, key), key + ".nipple", file);
    side.fold_height_mm = io::as_finite_double(io::require_key(n, "fold_height_mm", file, key),
                                               key + ".fold_height_mm", file);
    if (const YAML::Node tr = n["treatment"]) {
      side.treatment = tr.IsScalar() ? tr.Scalar() : "";
      if (side.treatment != "none" && side.treatment != "lumpectomy" &&
          side.treatment != "mastectomy")
        throw io::DatasetError(file, key + ".treatment: none, lumpectomy or mastectomy");
    }
    const YAML::Node base = io::require_key(n, "base", file, key);
    if (!base.IsSequence() || base.size() < 3)
      throw io::DatasetError(file, key + ".base: a list of at least 3 points [x, y, z]");
    for (std::size_t i = 0; i < base.size(); ++i)
      side.base.push_back(point(base[i], key + ".base[" + std::to_string(i) + "]", file));
  }
  return t;
}

void transform_breasts(BreastsTruth& t, const Eigen::Matrix4d& T) {
  const auto move = [&](Eigen::Vector3d& p) { p = (T * p.homogeneous()).head<3>(); };
  t.up = T.topLeftCorner<3, 3>() * t.up;
  move(t.sternal_notch);
  for (auto& s : t.sides) {
    move(s.nipple);
    for (auto& p : s.base) move(p);
  }
}

ClinicalMeasures measure_breasts(const std::vector<Eigen::Vector3f>& vertices,
                                 const std::vector<Eigen::Vector3i>& faces, const BreastsTruth& t,
                                 const std::vector<Eigen::Vector3f>* peak_points) {
  ClinicalMeasures m;
  std::array<double, 2> lowest{};
  for (std::size_t s = 0; s < 2; ++s) {
    eval::BreastVolumeOptions o;
    o.up = t.up;
    o.peak_points = peak_points;
    o.exclude = {t.sides[1 - s].base};
    const eval::BreastVolume b = eval::breast_volume(vertices, faces, t.sides[s].base, o);
    m.volume_mm3[s] = b.volume_mm3;
    m.nipple[s] = b.nipple;
    m.apex[s] = b.apex;
    m.facing[s] = b.normal;
    lowest[s] = b.lowest.dot(t.up);
    m.covered_pct[s] = b.covered_pct;
    m.wall_rms_mm[s] = b.wall_rms_mm;
  }
  derived(m, t);
  m.fold_difference_mm = lowest[0] - lowest[1];
  return m;
}

ClinicalMeasures truth_measures(const BreastsTruth& t) {
  ClinicalMeasures m;
  for (std::size_t s = 0; s < 2; ++s) {
    m.volume_mm3[s] = t.sides[s].volume_mm3;
    m.nipple[s] = t.sides[s].nipple;
    m.apex[s] = t.sides[s].nipple;
    m.covered_pct[s] = 100.0;
  }
  derived(m, t);
  m.fold_difference_mm = t.sides[0].fold_height_mm - t.sides[1].fold_height_mm;
  return m;
}

}  // namespace tb::model
