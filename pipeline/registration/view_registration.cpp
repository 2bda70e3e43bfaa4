#include "pipeline/registration/view_registration.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "eval/nearest.hpp"
#include "pipeline/registration/keypoints.hpp"
#include "pipeline/registration/scoring.hpp"
#include "pipeline/segmentation/vertical_cut.hpp"

namespace tb::reg {

void CoarseParams::validate() const {
  if (!(std::abs(pre_rotation_deg) <= 90.0))
    throw std::invalid_argument("coarse.pre_rotation_deg must be in [-90, 90]");
  if (!(max_correspondence_mm > 0.0))
    throw std::invalid_argument("coarse.max_correspondence_mm must be > 0");
  if (!(max_coarse_turn_deg >= 0.0 && max_coarse_turn_deg <= 180.0))
    throw std::invalid_argument("coarse.max_coarse_turn_deg must be in [0, 180]");
  (void)method_info(method);
}

cloud::ViewCloud transformed(const cloud::ViewCloud& c, const Eigen::Matrix4d& T) {
  cloud::ViewCloud out = c;
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>().cast<float>();
  for (auto& p : out.points) p = R * p + t;
  for (auto& n : out.normals) n = R * n;
  out.pixels.clear();  // no longer in its camera's frame
  return out;
}

cloud::ViewCloud frontal_half(const cloud::ViewCloud& frontal, bool positive_x) {
  const double x0 = seg::mean_x(frontal.points);
  std::vector<bool> keep(frontal.size());
  for (std::size_t i = 0; i < frontal.size(); ++i)
    keep[i] = positive_x ? frontal.points[i].x() >= x0 : frontal.points[i].x() <= x0;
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

std::array<PreAlignment, 4> pre_alignments(const cloud::ViewCloud& lateral,
                                           const cloud::ViewCloud& frontal,
                                           double pre_rotation_deg) {
  std::array<PreAlignment, 4> out;
  const Eigen::Vector3d c = lateral.centroid().cast<double>();
  std::size_t k = 0;
  for (const bool positive : {true, false}) {
    const cloud::ViewCloud half = frontal_half(frontal, positive);
    const eval::NearestNeighbors nn(half.points.empty() ? frontal.points : half.points);
    const Eigen::Vector3d ch = half.centroid().cast<double>();
    for (const double sign : {1.0, -1.0}) {
      PreAlignment& p = out[k++];
      p.rotation_deg = sign * pre_rotation_deg;
      p.positive_half = positive;
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(p.rotation_deg * M_PI / 180.0, Eigen::Vector3d::UnitY())
              .toRotationMatrix();
      p.T.topLeftCorner<3, 3>() = R;
      p.T.topRightCorner<3, 1>() = ch - R * c;  // rotate about c, then c onto the half's centroid
      p.rms_mm = half.points.size() < 3 ? INFINITY : alignment_rms(transformed(lateral, p.T), nn);
    }
  }
  return out;
}

namespace {

// The slope dz/dx of a least-squares plane z = a + b x through the cloud's surface: negative when
// the +x side of the surface is nearer the camera. Only points within 150 mm of the median depth
// count: a registration segment without outlier removal (S2, S3) keeps flying pixels half-way to
// the wall, and a few of them at 0.8 m behind the body outweigh the body's own slope.
double depth_slope_along_x(const cloud::ViewCloud& c) {
  if (c.points.empty()) return 0.0;
  std::vector<float> z;
  z.reserve(c.points.size());
  for (const auto& p : c.points) z.push_back(p.z());
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  const float z_med = z[z.size() / 2];
  double n = 0.0, mx = 0.0, mz = 0.0;
  for (const auto& p : c.points) {
    if (std::abs(p.z() - z_med) > 150.0f) continue;
    n += 1.0;
    mx += p.x();
    mz += p.z();
  }
  if (n < 3.0) return 0.0;
  mx /= n;
  mz /= n;
  double sxx = 0.0, sxz = 0.0;
  for (const auto& p : c.points) {
    if (std::abs(p.z() - z_med) > 150.0f) continue;
    const double dx = p.x() - mx;
    sxx += dx * dx;
    sxz += dx * (p.z() - mz);
  }
  return sxx > 0.0 ? sxz / sxx : 0.0;
}

}  // namespace

std::array<PreAlignment, 2> choose_pre_alignments(const cloud::ViewCloud& left,
                                                  const cloud::ViewCloud& right,
                                                  const cloud::ViewCloud& frontal,
                                                  const std::array<double, 2>& pre_rotation_deg,
                                                  LateralSides sides) {
  const auto l = pre_alignments(left, frontal, pre_rotation_deg[0]);
  const auto r = pre_alignments(right, frontal, pre_rotation_deg[1]);
  // pre_alignments' order: {+x half, +rot}, {+x, -rot}, {-x, +rot}, {-x, -rot}.
  if (sides == LateralSides::LeftAtPositiveX) return {l[1], r[2]};
  if (sides == LateralSides::LeftAtNegativeX) return {l[2], r[1]};
  // The geometry decides first: a lateral view's side turned towards the camera is nearer in
  // depth; it is the same image side of the body as in the frontal view (mirrored or not), so
  // that half of the frontal view is its match, and the pre-rotation turns that side away from
  // the camera (about the camera's y axis, pointing down: a negative angle moves +x back).
  auto by_geometry = [&](const cloud::ViewCloud& c, const std::array<PreAlignment, 4>& cand) {
    const bool near_positive = depth_slope_along_x(c) < 0.0;
    for (const auto& a : cand) {
      if (a.positive_half == near_positive && (a.rotation_deg < 0.0) == near_positive) return a;
    }
    return cand[0];
  };
  const PreAlignment gl = by_geometry(left, l), gr = by_geometry(right, r);
  if (gl.positive_half != gr.positive_half) return {gl, gr};
  // Both views look the same way (a near-frontal "lateral"): the joint choice with opposite
  // halves and directions whose summed nearest-neighbour RMS is smaller.
  std::array<PreAlignment, 2> best{l[0], r[3]};
  double best_sum = INFINITY;
  for (const auto& a : l) {
    for (const auto& b : r) {
      if (a.positive_half == b.positive_half || (a.rotation_deg < 0.0) == (b.rotation_deg < 0.0))
        continue;
      if (a.rms_mm + b.rms_mm < best_sum) {
        best_sum = a.rms_mm + b.rms_mm;
        best = {a, b};
      }
    }
  }
  return best;
}

CoarseStart coarse_register(const cloud::ViewCloud& lateral, const cloud::ViewCloud& frontal,
                            const CoarseParams& p, const PreAlignment& pre) {
  p.validate();
  const auto t0 = std::chrono::steady_clock::now();
  CoarseStart c;
  ViewRegistration& v = c.registration;
  if (lateral.size() < 3 || frontal.size() < 3) {
    v.fine.status = v.coarse.status = "failed";
    v.fine.message = "fewer than 3 points in the lateral or frontal registration cloud";
    return c;
  }
  v.T_pre = pre.T;
  v.pre_rotation_deg = pre.rotation_deg;
  v.frontal_half_positive_x = pre.positive_half;
  c.half = frontal_half(frontal, pre.positive_half);
  const cloud::ViewCloud& best_half = c.half;
  // Coarse ICP on the Delaunay keypoints of both clouds (or on the whole clouds).
  MethodConfig coarse_config;
  coarse_config.overrides["max_correspondence_mm"] = p.max_correspondence_mm;
  // Plain one-way pairs on the sparse keypoints (mutual pairs would leave too few of them).
  for (const auto& spec : method_info(p.method).params) {
    if (spec.name == "reciprocal") coarse_config.overrides["reciprocal"] = 0.0;
  }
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
  // The coarse result is kept only when it brings the whole lateral cloud nearer to the frontal
  // half than the pre-alignment did: on sparse hull keypoints ICP can also make things worse.
  c.T_coarse = v.T_pre;
  const eval::NearestNeighbors nn(best_half.points);
  const double pre_rms = alignment_rms(transformed(lateral, v.T_pre), nn);
  c.fit_rms_mm = pre_rms;
  if (v.coarse.ok()) {
    const Eigen::Matrix3d dR =
        v.coarse.T_target_source.topLeftCorner<3, 3>() * v.T_pre.topLeftCorner<3, 3>().transpose();
    v.coarse_turn_deg = Eigen::AngleAxisd(dR).angle() * 180.0 / M_PI;
    const double coarse_rms = alignment_rms(transformed(lateral, v.coarse.T_target_source), nn);
    v.coarse_accepted = v.coarse_turn_deg <= p.max_coarse_turn_deg && coarse_rms < pre_rms;
    if (v.coarse_accepted) {
      c.T_coarse = v.coarse.T_target_source;
      c.fit_rms_mm = coarse_rms;
    }
  }
  c.ok = true;
  c.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

ViewRegistration register_lateral(const cloud::ViewCloud& lateral, const cloud::ViewCloud& frontal,
                                  const Method& fine, const CoarseParams& p,
                                  const PreAlignment& pre) {
  return register_lateral_from(coarse_register(lateral, frontal, p, pre), lateral, fine);
}

ViewRegistration register_lateral_from(const CoarseStart& c, const cloud::ViewCloud& lateral,
                                       const Method& fine) {
  const auto t0 = std::chrono::steady_clock::now();
  ViewRegistration v = c.registration;
  if (!c.ok) return v;
  v.fine = fine.align(lateral, c.half, c.T_coarse);
  // Scored here, the same for every method (and outside the method's time).
  if (v.fine.ok()) score_result(lateral, c.half, kScoreDistanceMm, v.fine);
  v.T_frontal_lateral = v.fine.ok() ? v.fine.T_target_source : c.T_coarse;
  v.time_ms =
      c.time_ms +
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return v;
}

}  // namespace tb::reg
