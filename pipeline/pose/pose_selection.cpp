#include "pipeline/pose/pose_selection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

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
}

std::size_t PoseParams::min_frames() const {
  return 2 * static_cast<std::size_t>(std::ceil(3.0 * smoothing_sigma_frames)) + 1;
}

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
  // The foreground's depths (k-means works on them too) and their median: the border test's
  // depth limit.
  const std::vector<double> near(hist.begin() + split.lo_mm, hist.begin() + split.limit_mm + 1);
  const double median_mm =
      split.lo_mm + static_cast<double>(histogram_quantile(near, 0.5, split.near_px));
  const auto border_limit = static_cast<std::uint16_t>(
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
    const auto at = [&](int x) { return d[x] != 0 && d[x] <= border_limit; };
    if (at(0) || at(depth.cols - 1)) m.touches_side = true;
    n += count;
    sx += static_cast<double>(sum);
  }
  m.centroid_x = n > 0 ? sx / n : 0.0;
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

PoseSelection select_poses(const std::vector<FrameMeasure>& measures, const PoseParams& p) {
  p.validate();
  PoseSelection s;
  auto fail = [&](PoseStatus status, std::string message) {
    s.status = status;
    s.message = std::move(message);
    return s;
  };
  const std::size_t n = measures.size();
  if (n < p.min_frames()) {
    return fail(PoseStatus::TooFewFrames, std::to_string(n) +
                                              " paired frames; the smoothing (sigma " +
                                              std::to_string(p.smoothing_sigma_frames) +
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
  s.area.reserve(n);
  for (const auto& m : measures) s.area.push_back(m.closest_area_px);
  s.smoothed = gaussian_smooth(s.area, p.smoothing_sigma_frames);
  s.mean = std::accumulate(s.smoothed.begin(), s.smoothed.end(), 0.0) / static_cast<double>(n);
  std::vector<std::size_t> crossings;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const bool a = s.smoothed[i] >= s.mean, b = s.smoothed[i + 1] >= s.mean;
    if (a == b) continue;
    crossings.push_back(
        std::abs(s.smoothed[i] - s.mean) <= std::abs(s.smoothed[i + 1] - s.mean) ? i : i + 1);
  }
  if (crossings.size() < 2) {
    return fail(PoseStatus::NoCrossing, "the smoothed closest-region area crosses its mean " +
                                            std::to_string(crossings.size()) +
                                            " time(s); two are needed");
  }
  // The first and the last crossing: one from each side of the sequence.
  s.crossings = {crossings.front(), crossings.back()};
  const std::size_t frontal = (s.crossings[0] + s.crossings[1] + 1) / 2;
  const double cx0 = measures[s.crossings[0]].centroid_x, cx1 = measures[s.crossings[1]].centroid_x;
  const bool first_is_left = (p.left_view_side == LeftViewSide::Right) ? cx0 >= cx1 : cx0 < cx1;
  s.index = {first_is_left ? s.crossings[0] : s.crossings[1], frontal,
             first_is_left ? s.crossings[1] : s.crossings[0]};
  if (measures[frontal].touches_side) {
    return fail(PoseStatus::OutOfFrame,
                "the patient is partly out of the frame (the silhouette reaches the left or "
                "right image border) in the selected frontal frame");
  }
  return s;
}

}  // namespace tb::pose
