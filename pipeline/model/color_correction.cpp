#include "pipeline/model/color_correction.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "eval/color.hpp"
#include "eval/nearest.hpp"
#include "pipeline/cloud/color_transfer.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/images.hpp"

namespace tb::model {
namespace {

bool colored(const cloud::Rgb8& c) { return c[0] != 0 || c[1] != 0 || c[2] != 0; }

// The HD photo's colours under its mask.
std::vector<cloud::Rgb8> photo_body(const io::PatientPaths& paths, const std::string& view) {
  const cv::Mat photo = io::read_color_image(paths.hd_photo(view));
  const cv::Mat mask = io::read_mask_png(paths.hd_mask(view));
  if (mask.size() != photo.size())
    throw io::DatasetError(paths.hd_mask(view), "is not the size of " + view + ".png");
  std::vector<cloud::Rgb8> out;
  for (int y = 0; y < photo.rows; ++y)
    for (int x = 0; x < photo.cols; ++x)
      if (mask.at<std::uint8_t>(y, x)) {
        const cv::Vec3b& p = photo.at<cv::Vec3b>(y, x);
        out.push_back({p[2], p[1], p[0]});
      }
  if (out.empty()) throw io::DatasetError(paths.hd_mask(view), "holds no body pixel");
  return out;
}

}  // namespace

void color_from_frontal(Reconstruction& r, const Nipples& nipples, const FrontalColoring& o,
                        ColorCorrection& out) {
  if (r.model.rgb.size() != r.model.points.size())
    throw std::invalid_argument("color interpolation: the model has no colours");
  if (!(o.closest_mm > 0.0) || !(o.sphere_mm > 0.0) || !(o.shell_mm > 0.0) || o.neighbours < 1)
    throw std::invalid_argument(
        "color interpolation: closest_mm, sphere_mm, shell_mm and neighbours must be positive");
  std::vector<cloud::Rgb8>& rgb = r.model.rgb;
  const std::vector<Eigen::Vector3f>& pts = r.model.points;
  const std::size_t nf = std::min(r.model_view_points[0], pts.size());
  std::vector<Eigen::Vector3f> frontal;
  std::vector<cloud::Rgb8> frontal_rgb;
  for (std::size_t i = 0; i < nf; ++i)
    if (colored(rgb[i])) {
      frontal.push_back(pts[i]);
      frontal_rgb.push_back(rgb[i]);
    }
  if (frontal.empty()) return;
  const eval::NearestNeighbors fn(frontal);
  const float closest2 = static_cast<float>(o.closest_mm * o.closest_mm);
  std::size_t begin = nf;
  for (std::size_t side = 0; side < 2; ++side) {
    const std::size_t end = std::min(pts.size(), begin + r.model_view_points[1 + side]);
    // The frontal points on this side's spheres, by radius (shells of shell_mm), as unit
    // directions from the nipple.
    const Eigen::Vector3d& c = nipples[side];
    const auto shells = static_cast<std::size_t>(std::ceil(o.sphere_mm / o.shell_mm)) + 1;
    std::vector<std::vector<std::pair<Eigen::Vector3d, std::size_t>>> shell(shells);
    for (std::size_t k = 0; k < frontal.size(); ++k) {
      const Eigen::Vector3d d = frontal[k].cast<double>() - c;
      const double rho = d.norm();
      if (rho >= o.sphere_mm || rho <= 0.0) continue;
      shell[static_cast<std::size_t>(rho / o.shell_mm)].emplace_back(d / rho, k);
    }
    // Only frontal colours are read (frontal_rgb), so each lateral point is written in place.
    std::vector<std::pair<double, std::size_t>> nearest;
    for (std::size_t i = begin; i < end; ++i) {
      float d2 = 0.0f;
      const std::size_t k = fn.nearest_within(pts[i], closest2, d2);
      if (k != eval::NearestNeighbors::npos) {  // step (1)
        rgb[i] = frontal_rgb[k];
        ++out.from_frontal;
        continue;
      }
      const Eigen::Vector3d d = pts[i].cast<double>() - c;
      const double rho = d.norm();
      if (rho >= o.sphere_mm || rho <= 0.0) continue;
      // Step (2): the frontal points on the same sphere nearest in direction.
      const Eigen::Vector3d u = d / rho;
      nearest.clear();
      for (const auto& [dir, f] : shell[static_cast<std::size_t>(rho / o.shell_mm)])
        nearest.emplace_back(std::acos(std::clamp(dir.dot(u), -1.0, 1.0)), f);
      if (nearest.empty()) continue;
      const std::size_t n = std::min(o.neighbours, nearest.size());
      std::partial_sort(nearest.begin(), nearest.begin() + static_cast<long>(n), nearest.end());
      std::array<double, 3> sum{};
      double wsum = 0.0;
      for (std::size_t j = 0; j < n; ++j) {
        const double w = 1.0 / std::max(nearest[j].first, 1e-6);
        for (std::size_t ch = 0; ch < 3; ++ch) sum[ch] += w * frontal_rgb[nearest[j].second][ch];
        wsum += w;
      }
      for (std::size_t ch = 0; ch < 3; ++ch)
        rgb[i][ch] = static_cast<std::uint8_t>(std::clamp(std::lround(sum[ch] / wsum), 1L, 255L));
      ++out.interpolated;
    }
    begin = end;
  }
}

ColorCorrection correct_model_colors(const io::Patient& patient, Reconstruction& r,
                                     const Nipples* nipples, const FrontalColoring& options) {
  std::vector<cloud::Rgb8>& rgb = r.model.rgb;
  if (rgb.size() != r.model.points.size())
    throw std::invalid_argument("color transfer: the model has no colours");
  ColorCorrection out;
  if (nipples) color_from_frontal(r, *nipples, options, out);
  const std::array<const char*, 3> views = {"frontal", "left", "right"};
  std::size_t begin = 0;
  for (std::size_t v = 0; v < 3; ++v) {
    const std::size_t end = std::min(rgb.size(), begin + r.model_view_points[v]);
    std::vector<cloud::Rgb8> seen;
    for (std::size_t i = begin; i < end; ++i)
      if (colored(rgb[i])) seen.push_back(rgb[i]);
    if (!seen.empty()) {
      const cloud::ColorStats source = cloud::color_stats(seen);
      const cloud::ColorStats target = cloud::color_stats(photo_body(patient.paths(), views[v]));
      cloud::transfer_colors(seen, source, target);
      std::size_t k = 0;
      for (std::size_t i = begin; i < end; ++i)
        if (colored(rgb[i])) rgb[i] = seen[k++];
    }
    begin = end;
  }
  // The points no view coloured: their nearest coloured neighbour's colour.
  std::vector<Eigen::Vector3f> with;
  std::vector<cloud::Rgb8> with_rgb;
  for (std::size_t i = 0; i < rgb.size(); ++i)
    if (colored(rgb[i])) {
      with.push_back(r.model.points[i]);
      with_rgb.push_back(rgb[i]);
    }
  if (with.empty() || with.size() == rgb.size()) return out;
  const eval::NearestNeighbors nn(with);
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    if (colored(rgb[i])) continue;
    float d2 = 0.0f;
    rgb[i] = with_rgb[nn.nearest(r.model.points[i], d2)];
    ++out.filled;
  }
  return out;
}

ColorScorer::ColorScorer(const ReferenceScan& reference, const Reconstruction& r,
                         const FrontalShare* share)
    : reference_(&reference.mesh) {
  const io::Mesh& ref = reference.mesh;
  if (ref.colors.size() != ref.vertices.size())
    throw std::invalid_argument("color score: the reference has no vertex colours");
  const std::vector<Eigen::Vector3f> placed =
      place_in_reference(reference, r.model.points, r.views[1].depth_frame_id, share);
  const eval::NearestNeighbors nn(ref.vertices);
  vertex_.resize(placed.size());
  for (std::size_t i = 0; i < placed.size(); ++i) {
    float d2 = 0.0f;
    // Beyond 5 mm the point is not on the reference (arms, head, the room).
    vertex_[i] = nn.nearest_within(placed[i], 25.0f, d2);
  }
  const std::size_t nf = std::min(r.model_view_points[0], r.model.points.size());
  if (nf == 0 || nf == r.model.points.size()) return;
  const std::vector<Eigen::Vector3f> frontal(r.model.points.begin(),
                                             r.model.points.begin() + static_cast<long>(nf));
  const eval::NearestNeighbors fn(frontal);
  for (std::size_t i = nf; i < r.model.points.size(); ++i) {
    float d2 = 0.0f;
    const std::size_t k = fn.nearest_within(r.model.points[i], 9.0f, d2);
    if (k != eval::NearestNeighbors::npos) seams_.emplace_back(i, k);
  }
}

ColorScore ColorScorer::score(const std::vector<cloud::Rgb8>& rgb) const {
  if (rgb.size() != vertex_.size() || rgb.empty())
    throw std::invalid_argument("color score: the model has no colours");
  ColorScore s;
  std::vector<double> de;
  std::size_t uncolored = 0;
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    if (!colored(rgb[i])) {
      ++uncolored;
      continue;
    }
    if (vertex_[i] == eval::NearestNeighbors::npos) continue;
    de.push_back(eval::ciede2000(eval::srgb_to_lab(rgb[i]),
                                 eval::srgb_to_lab(reference_->colors[vertex_[i]])));
  }
  s.uncolored_pct = 100.0 * static_cast<double>(uncolored) / static_cast<double>(rgb.size());
  s.points = de.size();
  if (!de.empty()) {
    double sum = 0.0;
    for (const double d : de) sum += d;
    s.mean_de00 = sum / static_cast<double>(de.size());
    const auto at = de.begin() + static_cast<long>(0.95 * static_cast<double>(de.size() - 1));
    std::nth_element(de.begin(), at, de.end());
    s.p95_de00 = *at;
  }
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& [i, k] : seams_) {
    if (!colored(rgb[i]) || !colored(rgb[k])) continue;
    sum += eval::ciede2000(eval::srgb_to_lab(rgb[i]), eval::srgb_to_lab(rgb[k]));
    ++n;
  }
  if (n > 0) s.seam_de00 = sum / static_cast<double>(n);
  return s;
}

}  // namespace tb::model
