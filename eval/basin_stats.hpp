#pragma once

// The basin radius of the convergence-basin protocol (docs/basins.md), read off a
// success-vs-perturbation curve. Success rates carry Wilson's interval (eval/pose_hits.hpp).

#include <vector>

namespace tb::eval {

// The basin radius: the largest level L (of ascending `levels`) such that every level up to L
// has a success rate of at least `threshold`; -1 when the smallest level already falls short.
double basin_radius(const std::vector<double>& levels, const std::vector<double>& rates,
                    double threshold = 0.9);

// McNemar's exact test, two-sided, for paired successes: `b` pairs where only the first
// succeeded, `c` where only the second did; the binomial(b + c, 1/2) tail of min(b, c), doubled
// and capped at 1 (1 when there are no discordant pairs).
double mcnemar_exact_p(int b, int c);

}  // namespace tb::eval
