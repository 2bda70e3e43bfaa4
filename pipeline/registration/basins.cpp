#include "pipeline/registration/basins.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "eval/pose_hits.hpp"
#include "eval/summary.hpp"
#include "eval/transform_error.hpp"
#include "pipeline/io/hash.hpp"

namespace tb::reg {
namespace {

constexpr double kPi = 3.14159265358979323846;

// splitmix64: a portable stream, so the same seed gives the same starts on every machine.
struct SplitMix {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  Eigen::Vector3d direction() {  // uniform on the sphere (Archimedes: z uniform)
    const double z = 2.0 * uniform() - 1.0, phi = 2.0 * kPi * uniform();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  if (std::isinf(v.back())) {
    // Linear interpolation with an infinite neighbour is infinite: say so only past the finite
    // ones.
    const double pos = q / 100.0 * static_cast<double>(v.size() - 1);
    const auto hi = static_cast<std::size_t>(std::ceil(pos));
    if (std::isinf(v[hi])) return std::numeric_limits<double>::infinity();
  }
  return eval::percentile_sorted(v, q);
}

}  // namespace

void BasinProtocol::validate() const {
  if (rotation_deg.empty()) throw std::invalid_argument("--levels: the list of levels is empty");
  for (std::size_t i = 0; i < rotation_deg.size(); ++i) {
    const double l = rotation_deg[i];
    if (!std::isfinite(l) || l < 0.0 || l > 180.0)
      throw std::invalid_argument("--levels: " + std::to_string(l) +
                                  " is not a rotation of 0 to 180 degrees");
    if (i > 0 && l <= rotation_deg[i - 1])
      throw std::invalid_argument("--levels: the levels must ascend, each once");
  }
  if (!translation_mm.empty() && translation_mm.size() != rotation_deg.size())
    throw std::invalid_argument("--translations: " + std::to_string(translation_mm.size()) +
                                " values for " + std::to_string(rotation_deg.size()) +
                                " levels (give one per level, or none)");
  for (const double t : translation_mm)
    if (!std::isfinite(t) || t < 0.0)
      throw std::invalid_argument("--translations: " + std::to_string(t) +
                                  " is not a length of at least 0 mm");
  if (draws < 1) throw std::invalid_argument("--draws: must be at least 1");
}

std::vector<double> BasinProtocol::translations() const {
  if (!translation_mm.empty()) return translation_mm;
  const double top = rotation_deg.empty() ? 0.0 : rotation_deg.back();
  std::vector<double> t;
  for (const double l : rotation_deg) t.push_back(top > 0.0 ? 50.0 * l / top : 0.0);
  return t;
}

Eigen::Matrix4d basin_perturbation(const Eigen::Vector3d& centre, double rotation_deg,
                                   double translation_mm, std::uint64_t seed,
                                   const std::string& pair, int level, int draw) {
  std::uint64_t h = io::fnv1a64(pair.data(), pair.size());
  h = io::fnv1a64(&seed, sizeof seed, h);
  const std::int64_t ld[2] = {level, draw};
  h = io::fnv1a64(ld, sizeof ld, h);
  SplitMix rng{h};
  const Eigen::Vector3d axis = rng.direction();
  const Eigen::Vector3d shift = rng.direction() * translation_mm;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(rotation_deg * kPi / 180.0, axis).toRotationMatrix();
  Eigen::Matrix4d D = Eigen::Matrix4d::Identity();
  D.topLeftCorner<3, 3>() = R;
  D.topRightCorner<3, 1>() = centre - R * centre + shift;
  return D;
}

BasinTrial run_basin_trial(const RegistrationPair& pair, const std::string& method_name,
                           const Method& method, const BasinProtocol& protocol, int level,
                           int draw) {
  if (!pair.T_true)
    throw std::invalid_argument(pair.name + ": no T_true.txt: the protocol needs the true motion");
  const auto l = static_cast<std::size_t>(level);
  BasinTrial t;
  t.pair = pair.name;
  t.method = method_name;
  t.level = level;
  t.draw = draw;
  t.level_deg = protocol.rotation_deg.at(l);
  t.level_mm = protocol.translations().at(l);
  const Eigen::Vector3d c = pair.source.centroid().cast<double>();
  const Eigen::Matrix4d start =
      *pair.T_true *
      basin_perturbation(c, t.level_deg, t.level_mm, protocol.seed, pair.name, level, draw);
  const eval::TransformError e0 = eval::transform_error_at(start, *pair.T_true, c);
  t.start_rotation_deg = e0.rotation_deg;
  t.start_translation_mm = e0.translation_mm;
  const RegistrationResult r = method.align(pair.source, pair.target, start);
  t.status = r.status;
  t.reason = r.reason;
  t.iterations = r.iterations;
  t.time_ms = r.time_ms;
  t.rotation_error_deg = t.translation_error_mm = std::numeric_limits<double>::quiet_NaN();
  if (r.ok()) {
    const eval::TransformError e = eval::transform_error_at(r.T_target_source, *pair.T_true, c);
    t.rotation_error_deg = e.rotation_deg;
    t.translation_error_mm = e.translation_mm;
    t.success = e.rotation_deg <= protocol.success_rotation_deg &&
                e.translation_mm <= protocol.success_translation_mm;
  }
  return t;
}

std::vector<BasinCell> summarize_basins(const std::vector<BasinTrial>& trials,
                                        const std::vector<std::string>& methods,
                                        const BasinProtocol& protocol) {
  const std::vector<double> mm = protocol.translations();
  std::vector<BasinCell> out;
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& m : methods) {
    for (std::size_t l = 0; l < protocol.rotation_deg.size(); ++l) {
      BasinCell c;
      c.method = m;
      c.level = static_cast<int>(l);
      c.level_deg = protocol.rotation_deg[l];
      c.level_mm = mm[l];
      std::vector<double> rot, trans, its, ms;
      int ok = 0, n = 0;
      for (const BasinTrial& t : trials) {
        if (t.method != m || t.level != c.level) continue;
        ++n;
        ok += t.success ? 1 : 0;
        const bool finished = t.status == "ok";
        rot.push_back(finished ? t.rotation_error_deg : inf);
        trans.push_back(finished ? t.translation_error_mm : inf);
        its.push_back(t.iterations);
        ms.push_back(t.time_ms);
      }
      c.runs = n;
      c.successes = ok;
      c.success_rate = n > 0 ? static_cast<double>(ok) / n : 0.0;
      const eval::Proportion ci = eval::wilson_interval(ok, n);
      c.success_low = ci.lo;
      c.success_high = ci.hi;
      c.rotation_q50 = quantile(rot, 50);
      c.rotation_q75 = quantile(rot, 75);
      c.rotation_q95 = quantile(rot, 95);
      c.translation_q50 = quantile(trans, 50);
      c.translation_q75 = quantile(trans, 75);
      c.translation_q95 = quantile(trans, 95);
      c.median_iterations = quantile(its, 50);
      c.median_time_ms = quantile(ms, 50);
      out.push_back(c);
    }
  }
  return out;
}

std::vector<double> basin_radii(const std::vector<BasinCell>& cells,
                                const std::vector<std::string>& methods,
                                const BasinProtocol& protocol) {
  std::vector<double> out;
  for (const auto& m : methods) {
    std::vector<double> rates;
    for (const BasinCell& c : cells)
      if (c.method == m) rates.push_back(c.success_rate);
    out.push_back(eval::basin_radius(protocol.rotation_deg, rates, 0.9));
  }
  return out;
}

}  // namespace tb::reg
