#pragma once

// The convergence-basin protocol (docs/basins.md; Pomerleau et al. 2013's, as libpointmatcher and
// registration-recall benchmarks use it): each method is started from the true motion composed
// with a perturbation of a stated rotation about a uniformly drawn axis and a translation of a
// stated length in a uniformly drawn direction, at several magnitudes ("levels"), N draws a
// level, and its success within 2° / 10 mm is counted. Every method of a pair gets the same
// starts: a start depends only on the seed, the pair's name, the level and the draw.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "eval/basin_stats.hpp"
#include "pipeline/registration/method.hpp"
#include "pipeline/registration/pair_files.hpp"

namespace tb::reg {

struct BasinProtocol {
  std::vector<double> rotation_deg = {0, 2.5, 5, 10, 15, 20, 30, 45};  // ascending, >= 0
  // One per level; empty: 50 mm × level / the largest level (the levels' proportion).
  std::vector<double> translation_mm;
  int draws = 16;
  std::uint64_t seed = 1;
  double success_rotation_deg = 2.0, success_translation_mm = 10.0;

  // Throws std::invalid_argument naming --levels, --translations or --draws.
  void validate() const;
  std::vector<double> translations() const;  // resolved, one per level
};

// The perturbation Δ of (pair, level, draw), a rigid motion of the source's frame about
// `centre`: rotation by exactly `rotation_deg` about a uniform axis, then a shift of exactly
// `translation_mm` in a uniform direction. The start is T_true · Δ, whose error at `centre` is
// the level's rotation and translation.
Eigen::Matrix4d basin_perturbation(const Eigen::Vector3d& centre, double rotation_deg,
                                   double translation_mm, std::uint64_t seed,
                                   const std::string& pair, int level, int draw);

struct BasinTrial {
  std::string pair, method;
  int level = 0, draw = 0;
  double level_deg = 0.0, level_mm = 0.0;
  double start_rotation_deg = 0.0, start_translation_mm = 0.0;  // measured
  std::string status, reason;
  int iterations = 0;
  double time_ms = 0.0;
  double rotation_error_deg = 0.0, translation_error_mm = 0.0;  // NaN when status is not ok
  bool success = false;
};

// One registration of the protocol. The pair needs its true motion.
BasinTrial run_basin_trial(const RegistrationPair& pair, const std::string& method_name,
                           const Method& method, const BasinProtocol& protocol, int level,
                           int draw);

// Per method and level (in the given method order, then level order).
struct BasinCell {
  std::string method;
  int level = 0;
  double level_deg = 0.0, level_mm = 0.0;
  int runs = 0, successes = 0;
  double success_rate = 0.0, success_low = 0.0, success_high = 1.0;  // Wilson's 95 % interval
  // Quantiles (50/75/95 %) of the final errors; a run that failed counts as an infinite error.
  double rotation_q50 = 0, rotation_q75 = 0, rotation_q95 = 0;
  double translation_q50 = 0, translation_q75 = 0, translation_q95 = 0;
  double median_iterations = 0, median_time_ms = 0;
};
std::vector<BasinCell> summarize_basins(const std::vector<BasinTrial>& trials,
                                        const std::vector<std::string>& methods,
                                        const BasinProtocol& protocol);
// The basin radius of each method (eval::basin_radius at 90 %), in `methods` order.
std::vector<double> basin_radii(const std::vector<BasinCell>& cells,
                                const std::vector<std::string>& methods,
                                const BasinProtocol& protocol);

}  // namespace tb::reg
