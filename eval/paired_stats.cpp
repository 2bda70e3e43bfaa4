#include "eval/paired_stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "eval/summary.hpp"

namespace tb::eval {
namespace {

// Average ranks (1-based) of `v` in ascending order, and the sizes of the groups of ties.
std::vector<double> average_ranks(const std::vector<double>& v, std::vector<std::size_t>* ties) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    if (ties && j > i) ties->push_back(j - i + 1);
    i = j + 1;
  }
  return rank;
}

double normal_upper_tail(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

// Regularised lower incomplete gamma P(a, x) by its series (converges fast for x < a + 1).
double gamma_p_series(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 1000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-15) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Regularised upper incomplete gamma Q(a, x) by its continued fraction (modified Lentz), for
// x >= a + 1.
double gamma_q_fraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double chi_square_upper_tail(double x, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("chi-square: degrees of freedom must be > 0");
  if (!(x > 0.0)) return 1.0;
  const double a = 0.5 * dof, h = 0.5 * x;
  return h < a + 1.0 ? 1.0 - gamma_p_series(a, h) : gamma_q_fraction(a, h);
}

SignedRankTest wilcoxon_signed_rank(const std::vector<double>& differences, double zero_tolerance) {
  std::vector<double> magnitude;
  std::vector<bool> positive;
  for (const double d : differences) {
    if (!std::isfinite(d))
      throw std::invalid_argument("signed-rank test: a difference is not finite");
    if (std::abs(d) <= zero_tolerance) continue;
    magnitude.push_back(std::abs(d));
    positive.push_back(d > 0.0);
  }
  SignedRankTest t;
  t.n = magnitude.size();
  if (t.n == 0) return t;
  std::vector<std::size_t> ties;
  const std::vector<double> rank = average_ranks(magnitude, &ties);
  for (std::size_t i = 0; i < t.n; ++i) (positive[i] ? t.w_plus : t.w_minus) += rank[i];
  if (t.n <= kExactMaxPairs) {
    // Twice the ranks are integers even with ties; the distribution of twice W+ under the null,
    // each sign + or - with probability 1/2, by convolution.
    std::vector<double> p(1, 1.0);
    for (const double r : rank) {
      const auto step = static_cast<std::size_t>(std::lround(2.0 * r));
      std::vector<double> next(p.size() + step, 0.0);
      for (std::size_t s = 0; s < p.size(); ++s) {
        next[s] += 0.5 * p[s];
        next[s + step] += 0.5 * p[s];
      }
      p.swap(next);
    }
    const auto w = static_cast<std::size_t>(std::lround(2.0 * t.w_plus));
    const double lower = std::accumulate(p.begin(), p.begin() + static_cast<long>(w) + 1, 0.0);
    const double upper = std::accumulate(p.begin() + static_cast<long>(w), p.end(), 0.0);
    t.p_value = std::min(1.0, 2.0 * std::min(lower, upper));
    return t;
  }
  t.exact = false;
  const double n = static_cast<double>(t.n);
  double tie_term = 0.0;
  for (const std::size_t g : ties) tie_term += std::pow(static_cast<double>(g), 3) - g;
  const double mean = n * (n + 1.0) / 4.0;
  const double sd = std::sqrt(n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - tie_term / 48.0);
  if (sd <= 0.0) return t;
  const double z = std::max(0.0, std::abs(t.w_plus - mean) - 0.5) / sd;
  t.p_value = std::min(1.0, 2.0 * normal_upper_tail(z));
  return t;
}

std::optional<Interval> bootstrap_interval(const std::vector<double>& values, Statistic statistic,
                                           double level, int resamples, std::uint64_t seed) {
  if (!(level > 0.0 && level < 1.0))
    throw std::invalid_argument("bootstrap: level must be in (0, 1)");
  if (resamples < 1) throw std::invalid_argument("bootstrap: resamples must be >= 1");
  if (values.empty()) return std::nullopt;
  std::mt19937_64 rng(seed);
  const std::size_t n = values.size();
  std::vector<double> sample(n), stats(static_cast<std::size_t>(resamples));
  for (double& s : stats) {
    for (double& x : sample) {
      // The generator's own 64 bits modulo n: the same on every platform (unlike
      // std::uniform_int_distribution), with a bias below n / 2^64.
      const auto i = static_cast<std::size_t>(rng() % n);
      x = values[i];
    }
    s = statistic == Statistic::Mean ? mean(sample) : median(sample);
  }
  std::sort(stats.begin(), stats.end());
  const double tail = 50.0 * (1.0 - level);
  return Interval{percentile_sorted(stats, tail), percentile_sorted(stats, 100.0 - tail)};
}

std::vector<double> holm_adjust(const std::vector<double>& p_values) {
  const std::size_t m = p_values.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return p_values[a] < p_values[b]; });
  std::vector<double> out(m);
  double running = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const double adjusted = std::min(1.0, static_cast<double>(m - i) * p_values[order[i]]);
    running = std::max(running, adjusted);
    out[order[i]] = running;
  }
  return out;
}

FriedmanTest friedman(const std::vector<std::vector<double>>& table, bool lower_is_better) {
  FriedmanTest f;
  f.blocks = table.size();
  f.treatments = table.empty() ? 0 : table.front().size();
  if (f.treatments < 2) throw std::invalid_argument("Friedman test: needs at least 2 treatments");
  const double n = static_cast<double>(f.blocks), k = static_cast<double>(f.treatments);
  std::vector<double> rank_sum(f.treatments, 0.0);
  double tie_term = 0.0;
  for (const auto& block : table) {
    if (block.size() != f.treatments) {
      throw std::invalid_argument("Friedman test: every block needs " +
                                  std::to_string(f.treatments) + " values");
    }
    std::vector<double> v = block;
    if (!lower_is_better) {
      for (double& x : v) x = -x;
    }
    std::vector<std::size_t> ties;
    const std::vector<double> r = average_ranks(v, &ties);
    for (std::size_t j = 0; j < f.treatments; ++j) rank_sum[j] += r[j];
    for (const std::size_t g : ties) tie_term += std::pow(static_cast<double>(g), 3) - g;
  }
  f.average_ranks.resize(f.treatments);
  for (std::size_t j = 0; j < f.treatments; ++j) f.average_ranks[j] = n > 0 ? rank_sum[j] / n : 0.0;
  if (f.blocks == 0) return f;
  double spread = 0.0;
  for (const double r : rank_sum) spread += std::pow(r - n * (k + 1.0) / 2.0, 2);
  const double denominator = n * k * (k + 1.0) - tie_term / (k - 1.0);
  f.chi_square = denominator > 0.0 ? 12.0 * spread / denominator : 0.0;
  f.p_value = chi_square_upper_tail(f.chi_square, k - 1.0);
  // q_0.05 of the Studentized range divided by sqrt(2), for k = 2..10 (Demsar 2006, table 5a).
  static constexpr double kQ[] = {1.960, 2.343, 2.569, 2.728, 2.850, 2.949, 3.031, 3.102, 3.164};
  if (f.treatments <= 10) {
    f.critical_difference = kQ[f.treatments - 2] * std::sqrt(k * (k + 1.0) / (6.0 * n));
  }
  return f;
}

std::optional<BlandAltman> bland_altman(const std::vector<double>& a,
                                        const std::vector<double>& b) {
  if (a.size() != b.size())
    throw std::invalid_argument("bland_altman: " + std::to_string(a.size()) + " and " +
                                std::to_string(b.size()) + " measurements do not pair");
  if (a.size() < 2) return std::nullopt;
  BlandAltman out;
  out.n = a.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    out.differences.push_back(a[i] - b[i]);
    out.means.push_back(0.5 * (a[i] + b[i]));
  }
  out.bias = std::accumulate(out.differences.begin(), out.differences.end(), 0.0) /
             static_cast<double>(out.n);
  double ss = 0.0;
  for (const double d : out.differences) ss += (d - out.bias) * (d - out.bias);
  out.sd = std::sqrt(ss / static_cast<double>(out.n - 1));
  out.lower = out.bias - 1.96 * out.sd;
  out.upper = out.bias + 1.96 * out.sd;
  return out;
}

std::optional<Repeatability> repeatability(const std::vector<std::vector<double>>& groups) {
  Repeatability out;
  double ss = 0.0, sum = 0.0;
  std::size_t dof = 0;
  for (const std::vector<double>& g : groups) {
    if (g.size() < 2) continue;
    const double mean = std::accumulate(g.begin(), g.end(), 0.0) / static_cast<double>(g.size());
    for (const double v : g) ss += (v - mean) * (v - mean);
    dof += g.size() - 1;
    sum += std::accumulate(g.begin(), g.end(), 0.0);
    ++out.subjects;
    out.values += g.size();
  }
  if (out.subjects == 0) return std::nullopt;
  out.sem = std::sqrt(ss / static_cast<double>(dof));
  out.sdc = 1.96 * std::sqrt(2.0) * out.sem;
  const double grand = sum / static_cast<double>(out.values);
  out.sem_pct = grand != 0.0 ? 100.0 * out.sem / std::abs(grand) : 0.0;
  return out;
}

}  // namespace tb::eval
