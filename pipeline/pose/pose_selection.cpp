#include "pipeline/pose/pose_selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "pipeline/pose/kmeans1d.hpp"

namespace tb::pose {

void PoseParams::validate() const {
  foreground.validate();
  if (kmeans_classes < 2 || kmeans_classes > 16)
    throw std::invalid_argument("pose.kmeans_classes must be in [2, 16]");
  if (!(smoothing_sigma_frames > 0.0) || smoothing_sigma_frames > 1000.0) {
    throw std::invalid_argument("pose.smoothing_sigma_frames must be in (0, 1000]");
  }
  if (!(person_depth_span_mm > 0.0))
    throw std::invalid_argument("pose.person_depth_span_mm must be > 0");
  if (!(width_percentile >= 0.0 && width_percentile <= 1.0))
    throw std::invalid_argument("pose.width_percentile must be in [0, 1]");
  if (!(min_adapted_sigma_frames > 0.0) || min_adapted_sigma_frames > smoothing_sigma_frames) {
    throw std::invalid_argument(
        "pose.min_adapted_sigma_frames must be in (0, pose.smoothing_sigma_frames]");
  }
  if (!(lateral_level > 0.0 && lateral_level < 1.0))
    throw std::invalid_argument("pose.lateral_level must be in (0, 1)");
  if (!(frontal_level > 0.0 && frontal_level < 1.0))
    throw std::invalid_argument("pose.frontal_level must be in (0, 1)");
  if (!(frontal_sigma_frames > 0.0) || frontal_sigma_frames > 1000.0)
    throw std::invalid_argument("pose.frontal_sigma_frames must be in (0, 1000]");
  if (!(frontal_sigma_max_deg >= 0.0 && frontal_sigma_max_deg <= 180.0))
    throw std::invalid_argument("pose.frontal_sigma_max_deg must be in [0, 180]");
  if (!(out_of_frame_tolerance_pct >= 0.0 && out_of_frame_tolerance_pct <= 100.0))
    throw std::invalid_argument("pose.out_of_frame_tolerance_pct must be in [0, 100]");
  if (!(lateral_yaw_deg > 0.0 && lateral_yaw_deg < 90.0))
    throw std::invalid_argument("pose.lateral_yaw_deg must be in (0, 90)");
  if (!(yaw_sigma_deg >= 0.0 && yaw_sigma_deg <= 30.0))
    throw std::invalid_argument("pose.yaw_sigma_deg must be in [0, 30]");
  if (!(lateral_yaw_min_deg >= 0.0 && lateral_yaw_min_deg <= lateral_yaw_max_deg &&
        lateral_yaw_max_deg <= 90.0))
    throw std::invalid_argument(
        "pose.lateral_yaw_min_deg and pose.lateral_yaw_max_deg must satisfy 0 <= min <= max <= 90");
}

const char* to_string(LateralRule rule) { return io::name_of(kLateralRuleNames, rule); }

namespace {

std::size_t kernel_frames(double sigma) {
  return 2 * static_cast<std::size_t>(std::ceil(3.0 * sigma)) + 1;
}

}  // namespace

std::size_t PoseParams::min_frames() const {
  return kernel_frames(adapt_sigma ? min_adapted_sigma_frames : smoothing_sigma_frames);
}

double PoseParams::sigma_for(std::size_t frames) const {
  if (frames >= kernel_frames(smoothing_sigma_frames)) return smoothing_sigma_frames;
  if (!adapt_sigma || frames < min_frames()) return 0.0;
  // The largest sigma whose kernel, 2 * ceil(3 sigma) + 1 frames, fits.
  return std::max(min_adapted_sigma_frames,
                  std::floor(static_cast<double>(frames - 1) / 2.0) / 3.0);
}

const char* to_string(LeftViewSide side) { return io::name_of(kLeftViewSideNames, side); }

const char* to_string(PoseCriterion criterion) {
  return io::name_of(kPoseCriterionNames, criterion);
}

const char* to_string(FrontalRule rule) { return io::name_of(kFrontalRuleNames, rule); }

namespace {

// The patient's region of a frame: depth in (0, limit], the central connected region. Fills
// the width, depth slope and border fields of `m`. The mask and label images are kept per
// thread: fresh 1.2 MB label images every frame made this stage several times slower.
void measure_person(const cv::Mat& depth, std::uint16_t limit, double percentile, FrameMeasure& m) {
  thread_local cv::Mat mask, labels;
  depth_range_mask(depth, limit, mask);
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  const int person = central_component(labels, n);
  if (person == 0) return;
  std::vector<int> rows;
  rows.reserve(static_cast<std::size_t>(depth.rows));
  double sn = 0, sx = 0, sd = 0, sxx = 0, sxd = 0;
  for (int y = 0; y < depth.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const auto* d = depth.ptr<std::uint16_t>(y);
    int count = 0;
    for (int x = 0; x < depth.cols; ++x) {
      if (l[x] != person) continue;
      ++count;
      const double xd = x, dd = d[x];
      sx += xd;
      sd += dd;
      sxx += xd * xd;
      sxd += xd * dd;
    }
    if (count == 0) continue;
    sn += count;
    rows.push_back(count);
    m.left_border_rows += l[0] == person;
    m.right_border_rows += l[depth.cols - 1] == person;
  }
  m.person_rows = static_cast<int>(rows.size());
  const double var = sxx / sn - (sx / sn) * (sx / sn);
  if (var > 0.0) m.depth_slope_mm_per_px = (sxd / sn - (sx / sn) * (sd / sn)) / var;
  auto q = rows.begin() + static_cast<long>(percentile * static_cast<double>(rows.size() - 1));
  std::nth_element(rows.begin(), q, rows.end());
  m.width_px_at_1m = static_cast<double>(*q) * (sd / sn) / 1000.0;
}

}  // namespace

FrameMeasure measure_frame(const cv::Mat& depth, const PoseParams& p) {
  FrameMeasure m;
  if (p.foreground.largest_component) {
    // The mask's largest region only: measure on it (slower, one more pass per frame).
    const Foreground f = depth_foreground(depth, p.foreground);
    cv::Mat masked = cv::Mat::zeros(depth.size(), depth.type());
    depth.copyTo(masked, f.mask);
    ForegroundParams whole = p.foreground;
    whole.largest_component = false;
    PoseParams q = p;
    q.foreground = whole;
    FrameMeasure r = measure_frame(masked, q);
    r.has_depth = f.valid_px > 0;
    r.person = f.person;
    return r;
  }
  // Two passes: the 1 mm depth histogram (Otsu and k-means both work on it), then the
  // silhouette's centroid.
  const std::vector<double> hist = depth_histogram_mm(depth);
  const DepthSplit split = otsu_depth_split(hist, p.foreground.histogram_bins);
  m.has_depth = split.valid_px > 0;
  m.foreground_px = static_cast<int>(split.near_px);
  m.person =
      split.split && split.separation_mm >= p.foreground.min_separation_mm &&
      split.near_px >= p.foreground.min_foreground_fraction * static_cast<double>(depth.total());
  if (!m.person) return m;
  // The foreground's depths (k-means works on them too) and their median: the patient's region
  // lies within person_depth_span_mm behind it.
  const std::vector<double> near(hist.begin() + split.lo_mm, hist.begin() + split.limit_mm + 1);
  const double median_mm =
      split.lo_mm + static_cast<double>(histogram_quantile(near, 0.5, split.near_px));
  const auto person_limit = static_cast<std::uint16_t>(
      std::min<double>(split.limit_mm, median_mm + p.person_depth_span_mm));
  double sx = 0.0, n = 0.0;
  const auto limit = static_cast<std::uint16_t>(split.limit_mm);
  for (int y = 0; y < depth.rows; ++y) {
    const auto* d = depth.ptr<std::uint16_t>(y);
    int count = 0;
    long sum = 0;
    for (int x = 0; x < depth.cols; ++x) {
      const bool fg = d[x] != 0 && d[x] <= limit;
      count += fg;
      sum += fg ? x : 0;
    }
    n += count;
    sx += static_cast<double>(sum);
  }
  m.centroid_x = n > 0 ? sx / n : 0.0;
  measure_person(depth, person_limit, p.width_percentile, m);
  const KMeans1D km = kmeans_histogram(near, split.lo_mm, p.kmeans_classes);
  const double boundary = km.boundaries.empty() ? split.limit_mm : km.boundaries.front();
  double area = 0.0;
  for (std::size_t i = 0; i < near.size() && split.lo_mm + static_cast<double>(i) <= boundary; ++i)
    area += near[i];
  m.closest_area_px = static_cast<int>(area);
  return m;
}

std::vector<double> gaussian_smooth(const std::vector<double>& v, double sigma) {
  const int n = static_cast<int>(v.size());
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> w(static_cast<std::size_t>(2 * r + 1));
  for (int k = -r; k <= r; ++k)
    w[static_cast<std::size_t>(k + r)] = std::exp(-0.5 * k * k / (sigma * sigma));
  const double norm = std::accumulate(w.begin(), w.end(), 0.0);
  std::vector<double> out(v.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int k = -r; k <= r; ++k)
      s += w[static_cast<std::size_t>(k + r)] *
           v[static_cast<std::size_t>(std::clamp(i + k, 0, n - 1))];
    out[static_cast<std::size_t>(i)] = s / norm;
  }
  return out;
}

const char* to_string(PoseStatus s) {
  switch (s) {
    case PoseStatus::Ok:
      return "ok";
    case PoseStatus::AllInvalid:
      return "all_invalid";
    case PoseStatus::NoPerson:
      return "no_person";
    case PoseStatus::TooFewFrames:
      return "too_few_frames";
    case PoseStatus::NoCrossing:
      return "no_crossing";
    case PoseStatus::OutOfFrame:
      return "out_of_frame";
  }
  return "unknown";
}

namespace {

// Where a curve crosses a level: per crossing, the nearer of the two frames around it.
std::vector<std::size_t> level_crossings(const std::vector<double>& v, double level) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i + 1 < v.size(); ++i) {
    if ((v[i] >= level) == (v[i + 1] >= level)) continue;
    out.push_back(std::abs(v[i] - level) <= std::abs(v[i + 1] - level) ? i : i + 1);
  }
  return out;
}

// LevelSlope: the frame in [a, b] where `slope` is midway between slope[a] and slope[b], when it
// is monotonic over [a, b] (nullopt otherwise); of two frames around the crossing the nearer,
// and of several crossings (a flat stretch at the midway value) the one nearest `mid`.
std::optional<std::size_t> slope_midway(const std::vector<double>& slope, std::size_t a,
                                        std::size_t b, std::size_t mid) {
  if (b <= a || slope[b] == slope[a]) return std::nullopt;
  const double sign = slope[b] > slope[a] ? 1.0 : -1.0;
  for (std::size_t i = a; i < b; ++i) {
    if (sign * (slope[i + 1] - slope[i]) < 0.0) return std::nullopt;
  }
  const double level = 0.5 * (slope[a] + slope[b]);
  std::optional<std::size_t> best;
  const auto dist = [&](std::size_t k) { return k > mid ? k - mid : mid - k; };
  for (std::size_t i = a; i < b; ++i) {
    if ((slope[i] < level) == (slope[i + 1] < level)) continue;
    const std::size_t at = std::abs(slope[i] - level) <= std::abs(slope[i + 1] - level) ? i : i + 1;
    if (!best || dist(at) < dist(*best)) best = at;
  }
  return best;
}

// LateralRule::Yaw on one side of the frontal pose: the frames from `frontal` towards `end`
// (exclusive of neither), their yaw by the elliptic law against that side's narrowest width,
// written into `yaw`; the frame between the frontal pose and the narrowest one whose yaw is
// nearest `target`. nullopt when the side has no width range.
std::optional<std::size_t> yaw_pick(const std::vector<double>& w, std::size_t frontal,
                                    std::size_t end, double w_max, double target,
                                    std::vector<double>& yaw) {
  const std::size_t lo = std::min(frontal, end), hi = std::max(frontal, end);
  std::size_t narrowest = lo;
  for (std::size_t i = lo; i <= hi; ++i)
    if (w[i] < w[narrowest]) narrowest = i;
  const double w_min = w[narrowest];
  if (!(w_max > w_min)) return std::nullopt;
  for (std::size_t i = lo; i <= hi; ++i) {
    const double c2 =
        std::clamp((w[i] * w[i] - w_min * w_min) / (w_max * w_max - w_min * w_min), 0.0, 1.0);
    yaw[i] = std::acos(std::sqrt(c2)) * 180.0 / M_PI;
  }
  const std::size_t a = std::min(frontal, narrowest), b = std::max(frontal, narrowest);
  std::optional<std::size_t> best;
  for (std::size_t i = a; i <= b; ++i)
    if (!best || std::abs(yaw[i] - target) < std::abs(yaw[*best] - target)) best = i;
  return best;
}

std::string fmt_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

}  // namespace

PoseSelection select_poses(const std::vector<FrameMeasure>& measures, const PoseParams& p) {
  p.validate();
  PoseSelection s;
  auto fail = [&](PoseStatus status, std::string message) {
    s.status = status;
    s.message = std::move(message);
    return s;
  };
  const std::size_t n = measures.size();
  s.sigma_frames = p.sigma_for(n);
  if (s.sigma_frames <= 0.0) {
    return fail(
        PoseStatus::TooFewFrames,
        std::to_string(n) + " paired frames; the smoothing (sigma " +
            fmt_number(p.adapt_sigma ? p.min_adapted_sigma_frames : p.smoothing_sigma_frames) +
            ") needs at least " + std::to_string(p.min_frames()));
  }
  std::size_t with_depth = 0, with_person = 0;
  for (const auto& m : measures) {
    with_depth += m.has_depth;
    with_person += m.person;
  }
  if (with_depth == 0) return fail(PoseStatus::AllInvalid, "no frame has any valid depth pixel");
  if (with_person * 2 < n) {
    return fail(PoseStatus::NoPerson, "no person in front of the background in " +
                                          std::to_string(n - with_person) + " of " +
                                          std::to_string(n) + " frames");
  }
  const bool width = p.criterion == PoseCriterion::SilhouetteWidth;
  s.criterion = p.criterion;
  s.area.reserve(n);
  for (const auto& m : measures)
    s.area.push_back(width ? m.width_px_at_1m : static_cast<double>(m.closest_area_px));
  s.smoothed = gaussian_smooth(s.area, s.sigma_frames);
  s.mean = std::accumulate(s.smoothed.begin(), s.smoothed.end(), 0.0) / static_cast<double>(n);
  const auto [lo, hi] = std::minmax_element(s.smoothed.begin(), s.smoothed.end());
  s.level = width ? *lo + p.lateral_level * (*hi - *lo) : s.mean;
  const std::vector<std::size_t> crossings = level_crossings(s.smoothed, s.level);
  const char* curve = width ? "silhouette width" : "closest-region area";
  if (crossings.size() < 2) {
    return fail(PoseStatus::NoCrossing, std::string("the smoothed ") + curve + " crosses its " +
                                            (width ? "lateral level " : "mean ") +
                                            std::to_string(crossings.size()) +
                                            " time(s); two are needed");
  }
  // The first and the last crossing: one from each side of the sequence.
  s.crossings = {crossings.front(), crossings.back()};
  std::vector<double> slope;
  slope.reserve(n);
  for (const auto& m : measures) slope.push_back(m.depth_slope_mm_per_px);
  s.slope = gaussian_smooth(slope, s.sigma_frames);
  std::size_t frontal = (s.crossings[0] + s.crossings[1] + 1) / 2;
  if ((p.frontal_rule == FrontalRule::Level || p.frontal_rule == FrontalRule::LevelSlope) &&
      width) {
    s.frontal_sigma_frames = std::min(p.frontal_sigma_frames, s.sigma_frames);
    if (p.frontal_sigma_max_deg > 0.0) {
      s.frontal_sigma_frames =
          std::min(s.frontal_sigma_frames,
                   std::max(0.5, p.frontal_sigma_max_deg * static_cast<double>(n) / 180.0));
    }
    s.frontal_smoothed = s.frontal_sigma_frames == s.sigma_frames
                             ? s.smoothed
                             : gaussian_smooth(s.area, s.frontal_sigma_frames);
    const auto [flo, fhi] =
        std::minmax_element(s.frontal_smoothed.begin(), s.frontal_smoothed.end());
    const std::vector<std::size_t> inner =
        level_crossings(s.frontal_smoothed, *flo + p.frontal_level * (*fhi - *flo));
    if (inner.size() >= 2) frontal = (inner.front() + inner.back() + 1) / 2;
    if (inner.size() >= 2 && p.frontal_rule == FrontalRule::LevelSlope) {
      s.frontal_slope = gaussian_smooth(slope, s.frontal_sigma_frames);
      if (const auto at = slope_midway(s.frontal_slope, inner.front(), inner.back(), frontal))
        frontal = *at;
    }
  } else if (p.frontal_rule == FrontalRule::Symmetry) {
    const std::size_t mid = frontal;
    std::size_t best = n;
    for (std::size_t i = s.crossings[0]; i < s.crossings[1]; ++i) {
      if ((s.slope[i] < 0.0) == (s.slope[i + 1] < 0.0)) continue;
      const std::size_t at = std::abs(s.slope[i]) <= std::abs(s.slope[i + 1]) ? i : i + 1;
      const auto dist = [&](std::size_t k) { return k > mid ? k - mid : mid - k; };
      if (best == n || dist(at) < dist(best)) best = at;
    }
    if (best < n) frontal = best;
  }
  bool first_is_left = false;
  if (p.left_view_side == LeftViewSide::DepthSlope) {
    first_is_left = s.slope[s.crossings[0]] < s.slope[s.crossings[1]];
  } else {
    const double cx0 = measures[s.crossings[0]].centroid_x,
                 cx1 = measures[s.crossings[1]].centroid_x;
    first_is_left = (p.left_view_side == LeftViewSide::Right) ? cx0 >= cx1 : cx0 < cx1;
  }
  std::array<std::size_t, 2> lateral = s.crossings;  // in sequence order
  if (p.lateral_rule != LateralRule::Level && width) {
    s.yaw_sigma_frames = std::max(1.0, p.yaw_sigma_deg * static_cast<double>(n) / 180.0);
    const std::vector<double> w =
        p.yaw_sigma_deg > 0.0 ? gaussian_smooth(s.area, s.yaw_sigma_frames) : s.area;
    const double w_max = *std::max_element(w.begin(), w.end());
    s.yaw_deg.assign(n, 0.0);
    const auto before = yaw_pick(w, frontal, 0, w_max, p.lateral_yaw_deg, s.yaw_deg);
    const auto after = yaw_pick(w, frontal, n - 1, w_max, p.lateral_yaw_deg, s.yaw_deg);
    const std::array<std::optional<std::size_t>, 2> yaw_picks{before, after};
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t level_pick = lateral[k];
      const bool inside = s.yaw_deg[level_pick] >= p.lateral_yaw_min_deg &&
                          s.yaw_deg[level_pick] <= p.lateral_yaw_max_deg;
      const bool on_its_side =
          yaw_picks[k].has_value() &&
          (k == 0 ? yaw_picks[k].value() < frontal : yaw_picks[k].value() > frontal);
      if (p.lateral_rule == LateralRule::LevelYaw && inside) {
        ++s.level_picks_kept;
      } else if (on_its_side) {
        lateral[k] = yaw_picks[k].value();
      }
    }
  }
  s.index = {first_is_left ? lateral[0] : lateral[1], frontal,
             first_is_left ? lateral[1] : lateral[0]};
  const FrameMeasure& f = measures[frontal];
  const int border = std::max(f.left_border_rows, f.right_border_rows);
  const double share = f.person_rows > 0 ? 100.0 * border / f.person_rows : 0.0;
  if (border > 0 && share > p.out_of_frame_tolerance_pct) {
    return fail(PoseStatus::OutOfFrame,
                std::string("the patient is partly out of the frame in the selected frontal frame "
                            "(pair ") +
                    std::to_string(frontal) + "): she reaches the " +
                    (f.left_border_rows >= f.right_border_rows ? "left" : "right") +
                    " image border on " + std::to_string(border) + " of her " +
                    std::to_string(f.person_rows) + " rows (" + fmt_number(share) +
                    " %; the tolerance, pose.out_of_frame_tolerance_pct, is " +
                    fmt_number(p.out_of_frame_tolerance_pct) + " %)");
  }
  return s;
}

}  // namespace tb::pose
