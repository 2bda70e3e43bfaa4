#include "pipeline/registration/view_registration.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "eval/nearest.hpp"
#include "pipeline/registration/keypoints.hpp"
#include "pipeline/segmentation/vertical_cut.hpp"

namespace tb::reg {

void CoarseParams::validate() const {
  if (!(std::abs(pre_rotation_deg) <= 90.0)) throw std::invalid_argument("coarse.pre_rotation_deg must be in [-90, 90]");
  if (!(max_correspondence_mm > 0.0)) throw std::invalid_argument("coarse.max_correspondence_mm must be > 0");
  (void)method_info(method);
}

cloud::ViewCloud transformed(const cloud::ViewCloud& c, const Eigen::Matrix4d& T) {
  cloud::ViewCloud out = c;
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>().cast<float>();
  for (auto& p : out.points) p = R * p + t;
  for (auto& n : out.normals) n = R * n;
  return out;
}

cloud::ViewCloud frontal_half(const cloud::ViewCloud& frontal, bool positive_x) {
  const double x0 = seg::mean_x(frontal.points);
  std::vector<bool> keep(frontal.size());
  for (std::size_t i = 0; i < frontal.size(); ++i) keep[i] = positive_x ? frontal.points[i].x() >= x0 : frontal.points[i].x() <= x0;
  return cloud::select(frontal, keep);
}

namespace {

// RMS of nearest-neighbour distances (each capped at 50 mm) of up to 2000 source points.
double alignment_rms(const cloud::ViewCloud& source, const eval::NearestNeighbors& target) {
  const std::size_t step = std::max<std::size_t>(1, source.size() / 2000);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < source.size(); i += step) {
    float d2 = 0.0f;
    target.nearest(source.points[i], d2);
    sum += std::min(d2, 2500.0f);
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : INFINITY;
}

cloud::ViewCloud subset(const cloud::ViewCloud& c, const std::vector<std::size_t>& idx) {
  cloud::ViewCloud out;
  for (const std::size_t i : idx) out.points.push_back(c.points[i]);
  return out;
}

}  // namespace

ViewRegistration register_lateral(const cloud::ViewCloud& lateral, const cloud::ViewCloud& frontal, const Method& fine,
                                  const CoarseParams& p) {
  p.validate();
  const auto t0 = std::chrono::steady_clock::now();
  ViewRegistration v;
  if (lateral.size() < 3 || frontal.size() < 3) {
    v.fine.status = v.coarse.status = "failed";
    v.fine.message = "fewer than 3 points in the lateral or frontal registration cloud";
    return v;
  }
  // Pre-alignment: the turn's direction and the frontal half are not known in advance (they
  // depend on the protocol's direction and on mirroring), so of the four candidates (±25°, either
  // half) the one that brings the lateral cloud nearest to the frontal one is taken.
  const Eigen::Vector3d c = lateral.centroid().cast<double>();
  double best = INFINITY;
  cloud::ViewCloud best_half;
  for (const bool positive : {true, false}) {
    const cloud::ViewCloud half = frontal_half(frontal, positive);
    if (half.size() < 3) continue;
    const eval::NearestNeighbors nn(half.points);
    const Eigen::Vector3d ch = half.centroid().cast<double>();
    for (const double sign : {1.0, -1.0}) {
      Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
      const Eigen::Matrix3d R = Eigen::AngleAxisd(sign * p.pre_rotation_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
      T.topLeftCorner<3, 3>() = R;
      T.topRightCorner<3, 1>() = ch - R * c;  // rotate about c, then c onto the half's centroid
      const double rms = alignment_rms(transformed(lateral, T), nn);
      if (rms < best) {
        best = rms;
        v.T_pre = T;
        v.pre_rotation_deg = sign * p.pre_rotation_deg;
        v.frontal_half_positive_x = positive;
        best_half = half;
      }
    }
  }
  // Coarse ICP on the Delaunay keypoints of both clouds (or on the whole clouds).
  MethodConfig coarse_config;
  coarse_config.overrides["max_correspondence_mm"] = p.max_correspondence_mm;
  const auto coarse = make_method(p.method, coarse_config);
  if (p.keypoints) {
    const cloud::ViewCloud ks = subset(lateral, delaunay_boundary_keypoints(lateral.points));
    const cloud::ViewCloud kt = subset(best_half, delaunay_boundary_keypoints(best_half.points));
    v.keypoints_source = ks.size();
    v.keypoints_target = kt.size();
    v.coarse = coarse->align(ks, kt, v.T_pre);
  } else {
    v.keypoints_source = lateral.size();
    v.keypoints_target = best_half.size();
    v.coarse = coarse->align(lateral, best_half, v.T_pre);
  }
  const Eigen::Matrix4d T_coarse = v.coarse.ok() ? v.coarse.T_target_source : v.T_pre;
  v.fine = fine.align(lateral, best_half, T_coarse);
  v.T_frontal_lateral = v.fine.ok() ? v.fine.T_target_source : T_coarse;
  v.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return v;
}

}  // namespace tb::reg
