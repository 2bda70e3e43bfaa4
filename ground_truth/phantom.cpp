#include "ground_truth/phantom.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "ground_truth/body_mesh_util.hpp"
#include "ground_truth/math_util.hpp"

namespace tb::gt {
using detail::rgb;

namespace {

// Perimeter of an ellipse with half-axes a, b (Ramanujan's second approximation, < 1e-4 rel.).
double ellipse_perimeter(double a, double b) {
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  return kPi * (a + b) * (1.0 + 3.0 * h / (10.0 + std::sqrt(4.0 - 3.0 * h)));
}

// Monotone piecewise-cubic (Fritsch–Carlson) interpolation through (xs, ys), clamped at the ends.
double pchip(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  const std::size_t n = xs.size();
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  std::size_t k = 0;
  while (k + 2 < n && x > xs[k + 1]) ++k;
  auto slope = [&](std::size_t i) { return (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]); };
  auto tangent = [&](std::size_t i) {
    if (i == 0) return slope(0);
    if (i == n - 1) return slope(n - 2);
    const double s0 = slope(i - 1), s1 = slope(i);
    if (s0 * s1 <= 0.0) return 0.0;
    return 2.0 / (1.0 / s0 + 1.0 / s1);
  };
  const double h = xs[k + 1] - xs[k];
  const double t = (x - xs[k]) / h;
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * ys[k] + (t3 - 2 * t2 + t) * h * tangent(k) +
         (-2 * t3 + 3 * t2) * ys[k + 1] + (t3 - t2) * h * tangent(k + 1);
}

}  // namespace

const char* body_part_name(BodyPart p) {
  switch (p) {
    case BodyPart::Background:
      return "background";
    case BodyPart::TorsoRigid:
      return "torso_rigid";
    case BodyPart::BreastLeft:
      return "breast_left";
    case BodyPart::BreastRight:
      return "breast_right";
    case BodyPart::ArmLeft:
      return "arm_left";
    case BodyPart::ArmRight:
      return "arm_right";
    case BodyPart::NeckHead:
      return "neck_head";
    case BodyPart::Abdomen:
      return "abdomen";
    case BodyPart::Legs:
      return "legs";
  }
  return "?";
}

void BodyMesh::append(const BodyMesh& o) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), o.vertices.begin(), o.vertices.end());
  normals.insert(normals.end(), o.normals.begin(), o.normals.end());
  labels.insert(labels.end(), o.labels.begin(), o.labels.end());
  albedo.insert(albedo.end(), o.albedo.begin(), o.albedo.end());
  for (const auto& f : o.faces) faces.emplace_back(f + Eigen::Vector3i::Constant(base));
}

Phantom::Phantom(const BodyParams& params, const BreathingParams& breathing,
                 const MeshResolution& resolution)
    : p_(params), breathing_(breathing), res_(resolution), H_(params.height_mm) {
  // Key levels as fractions of stature (adult female proportions, e.g. Drillis & Contini 1966;
  // ANSUR II landmark heights): hip 0.505, waist 0.625, underbust 0.705, armpit 0.75,
  // acromion 0.805, neck base 0.838, chin 0.87.
  auto from_circ = [](double circ, double depth_ratio, double front_share, double cz, double n) {
    const double a = circ / ellipse_perimeter(1.0, depth_ratio);
    const double b = a * depth_ratio;
    return Section{a, 2 * b * front_share, 2 * b * (1 - front_share), cz, n};
  };
  const double chest_wall = p_.underbust_circ_mm * 1.06;
  y_armpit_ = 0.75 * H_;
  y_shoulder_ = 0.805 * H_;  // acromion
  y_neck_base_ = 0.838 * H_;
  key_y_ = {0.44 * H_, 0.505 * H_,  0.625 * H_,   0.705 * H_,
            y_armpit_, y_shoulder_, y_neck_base_, 0.87 * H_};
  const std::vector<Section> key = {
      from_circ(p_.hip_circ_mm * 0.93, 0.78, 0.47, 0.0, 2.3),
      from_circ(p_.hip_circ_mm, 0.74, 0.45, 0.0, 2.4),
      from_circ(p_.waist_circ_mm, 0.72, 0.52, 5.0, 2.3),
      from_circ(p_.underbust_circ_mm, 0.70, 0.55, 12.0, 2.4),
      from_circ(chest_wall, 0.62, 0.55, 12.0, 2.5),
      Section{p_.shoulder_width_mm / 2.0 + 12.0, 62.0, 58.0, -5.0, 2.8},
      Section{60.0, 55.0, 52.0, 5.0, 2.0},
      Section{54.0, 50.0, 48.0, 12.0, 2.0},
  };
  for (const auto& k : key) {
    key_a_.push_back(k.a);
    key_bf_.push_back(k.bf);
    key_bb_.push_back(k.bb);
    key_cz_.push_back(k.cz);
    key_n_.push_back(k.n);
  }
  y_bust_ = 0.722 * H_;
  x_armpit_ = section(y_armpit_).a * 0.93;
  y_imf_ = std::min(y_bust_ - p_.breast_left.nipple_drop_mm - p_.breast_left.lower_mm,
                    y_bust_ - p_.breast_right.nipple_drop_mm - p_.breast_right.lower_mm);
  std::vector<double> thetas(static_cast<std::size_t>(res_.torso_cols));
  for (int c = 0; c < res_.torso_cols; ++c)
    thetas[static_cast<std::size_t>(c)] = -kPi + 2 * kPi * c / res_.torso_cols;
  render_grid_ = build_grid(torso_rows(0.44 * H_, 0.885 * H_, res_.torso_rows), thetas, true);
  head_ = head();
}

Phantom::Section Phantom::section(double y) const {
  return {pchip(key_y_, key_a_, y), pchip(key_y_, key_bf_, y), pchip(key_y_, key_bb_, y),
          pchip(key_y_, key_cz_, y), pchip(key_y_, key_n_, y)};
}

// Height of one breast above the chest wall at (x, y); side 0 = left (+x), 1 = right.
double Phantom::breast_height(int side, double x, double y, double& areola, bool& inside) const {
  const BreastParams& b = side == 0 ? p_.breast_left : p_.breast_right;
  const double xn = (side == 0 ? 1.0 : -1.0) * p_.inter_nipple_mm / 2.0;
  const double yn = y_bust_ - b.nipple_drop_mm;
  const double u = x - xn, v = y - yn;
  const double V = v > 0 ? b.upper_mm : b.lower_mm;
  const double r2 = (u / b.width_mm) * (u / b.width_mm) + (v / V) * (v / V);
  areola = 0.0;
  inside = r2 < 1.0;
  if (!inside) return 0.0;
  const bool treated =
      p_.treatment != Treatment::None && (p_.treated_both || p_.treated_left == (side == 0));
  if (treated && p_.treatment == Treatment::Mastectomy)
    return -3.0 * (1.0 - r2);  // flat, slightly hollow
  // Upper pole concave and gentle, lower pole full, ending in the fold: the exponent changes
  // smoothly from below to above the nipple.
  const double e = 0.55 + (1.8 - 0.55) * smoothstep(-0.3, 0.5, v / V);
  double h = b.projection_mm * std::pow(1.0 - r2, e);
  const double d2 = u * u + v * v;
  h += 5.0 * std::exp(-d2 / (2.0 * 4.5 * 4.5));  // nipple
  const double r_areola = 16.0 + 2.0 * p_.cup;
  areola = 1.0 - smoothstep(r_areola - 2.0, r_areola + 1.0, std::sqrt(d2));
  if (treated && p_.treatment == Treatment::Lumpectomy) {
    // Volume loss in the upper-outer quadrant, where most conservative surgery happens.
    const double cu = (side == 0 ? 1.0 : -1.0) * 0.45 * b.width_mm, cv = 0.35 * b.upper_mm;
    const double dd = (u - cu) * (u - cu) + (v - cv) * (v - cv);
    h -= p_.lumpectomy_depth_mm *
         std::exp(-dd / (2.0 * p_.lumpectomy_radius_mm * p_.lumpectomy_radius_mm));
    h = std::max(h, -2.0);
  }
  return h;
}

Phantom::SurfacePoint Phantom::torso_point(double y, double theta) const {
  const Section s = section(y);
  const double st = std::sin(theta), ct = std::cos(theta);
  auto spow = [](double v, double e) { return (v < 0 ? -1.0 : 1.0) * std::pow(std::abs(v), e); };
  SurfacePoint out;
  const double x = s.a * spow(st, 2.0 / s.n);
  const double z = s.cz + (ct >= 0 ? s.bf : s.bb) * spow(ct, 2.0 / s.n);
  Eigen::Vector3d p(x, y, z);
  const double front = std::max(0.0, ct);

  // Breasts: displaced forward (and downward by ptosis over the lower pole).
  std::uint8_t label = static_cast<std::uint8_t>(BodyPart::TorsoRigid);
  double areola_w = 0.0;
  if (breasts_ && front > 0.05) {
    for (int side = 0; side < 2; ++side) {
      double areola = 0.0;
      bool inside = false;
      const double h = breast_height(side, x, y, areola, inside);
      if (!inside) continue;
      const BreastParams& b = side == 0 ? p_.breast_left : p_.breast_right;
      const double v = (y - (y_bust_ - b.nipple_drop_mm)) / b.lower_mm;
      const double sag = b.ptosis * std::clamp(0.6 - 0.8 * v, 0.0, 1.0);
      const Eigen::Vector3d dir = Eigen::Vector3d(0.25 * st, -0.55 * sag, 1.0).normalized();
      p += h * front * dir;
      areola_w = std::max(areola_w, areola);
      label = static_cast<std::uint8_t>(side == 0 ? BodyPart::BreastLeft : BodyPart::BreastRight);
    }
  }
  // Abdomen protrusion.
  const double abd =
      p_.abdomen_protrusion_mm * std::exp(-std::pow((y - 0.585 * H_) / (0.06 * H_), 2.0));
  p.z() += abd * front * front;

  // Regions.
  if (y > y_neck_base_) {
    label = static_cast<std::uint8_t>(BodyPart::NeckHead);
  } else if (y > y_armpit_ - 40.0 && std::abs(x) - x_armpit_ > (y - y_armpit_)) {
    label =
        static_cast<std::uint8_t>(x > 0 ? BodyPart::ArmLeft : BodyPart::ArmRight);  // shoulder cap
  } else if (y > y_shoulder_) {
    // Above the shoulder line, up to the neck base: the root of the neck and the upper
    // trapezius, which the head and the arms move. The rigid torso is the part between the
    // shoulders and the fold (thesis §4.3: TL at the shoulders).
    label = static_cast<std::uint8_t>(BodyPart::NeckHead);
  } else if (y < 0.47 * H_) {
    label = static_cast<std::uint8_t>(BodyPart::Legs);
  } else if (y < y_imf_) {
    label = static_cast<std::uint8_t>(BodyPart::Abdomen);  // below the fold, breast or not
  }
  double mix[3];
  for (int c = 0; c < 3; ++c)
    mix[c] = p_.skin_rgb[c] + (p_.areola_rgb[c] - p_.skin_rgb[c]) * areola_w;
  out.albedo = rgb(mix);
  const Clothing& cloth = p_.clothing;
  const double band_top = cloth.waist_height_frac * H_;
  if (cloth.waistband && y <= band_top) {
    // The cloth stands off the skin, radially from the section's centre; the waistband itself,
    // its top 35 mm, a little more.
    const double rim = y > band_top - 35.0 ? 2.5 : 0.0;
    const Eigen::Vector3d out_dir = Eigen::Vector3d(p.x(), 0.0, p.z() - s.cz).normalized();
    p += (cloth.thickness_mm + rim) * out_dir;
    out.albedo = rgb(cloth.rgb, rim > 0.0 ? 0.8 : 1.0);
  }
  out.p = p;
  out.label = label;
  // Breathing: the chest wall rises between the underbust and the armpits, the abdomen below.
  out.w_chest = smoothstep(0.66 * H_, 0.70 * H_, y) * (1.0 - smoothstep(0.77 * H_, 0.81 * H_, y)) *
                (0.3 + 0.7 * front);
  out.w_abdomen = std::exp(-std::pow((y - 0.6 * H_) / (0.05 * H_), 2.0)) * front;
  out.w_twist = 1.0 - smoothstep(0.55 * H_, y_imf_, y);
  return out;
}

std::vector<double> Phantom::torso_rows(double y0, double y1, int rows) const {
  // Rows evenly spaced along the lateral profile (y, a(y)), so the steep shoulder slope is as
  // finely sampled as the rest.
  const int dense = 2000;
  std::vector<double> ys(dense + 1), s(dense + 1, 0.0);
  for (int i = 0; i <= dense; ++i) ys[static_cast<std::size_t>(i)] = y0 + (y1 - y0) * i / dense;
  for (int i = 1; i <= dense; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double da = section(ys[k]).a - section(ys[k - 1]).a;
    s[k] = s[k - 1] + std::hypot(ys[k] - ys[k - 1], da);
  }
  std::vector<double> out;
  std::size_t k = 0;
  for (int r = 0; r < rows; ++r) {
    const double target = s.back() * r / (rows - 1);
    while (k + 1 < s.size() - 1 && s[k + 1] < target) ++k;
    const double t = (target - s[k]) / std::max(1e-12, s[k + 1] - s[k]);
    out.push_back(ys[k] + t * (ys[k + 1] - ys[k]));
  }
  return out;
}

Phantom::Grid Phantom::build_grid(const std::vector<double>& ys, const std::vector<double>& thetas,
                                  bool closed) const {
  Grid g;
  BodyMesh& m = g.rest;
  const int R = static_cast<int>(ys.size()), C = static_cast<int>(thetas.size());
  std::vector<SurfacePoint> pts(static_cast<std::size_t>(R) * C);
#pragma omp parallel for schedule(static)
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) {
      pts[static_cast<std::size_t>(r) * C + c] =
          torso_point(ys[static_cast<std::size_t>(r)], thetas[static_cast<std::size_t>(c)]);
    }
  }
  auto at = [&](int r, int c) -> const Eigen::Vector3d& {
    c = closed ? (c + C) % C : std::clamp(c, 0, C - 1);
    return pts[static_cast<std::size_t>(std::clamp(r, 0, R - 1)) * C + c].p;
  };
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) {
      const SurfacePoint& sp = pts[static_cast<std::size_t>(r) * C + c];
      // Outward normal from the grid tangents: columns run around towards +x at the front, rows up.
      const Eigen::Vector3d du = at(r, c + 1) - at(r, c - 1);
      const Eigen::Vector3d dv = at(r + 1, c) - at(r - 1, c);
      Eigen::Vector3d n = du.cross(dv);
      if (n.norm() < 1e-12) n = Eigen::Vector3d(sp.p.x(), 0, sp.p.z() - section(sp.p.y()).cz);
      m.vertices.push_back(sp.p.cast<float>());
      m.normals.push_back(n.normalized().cast<float>());
      m.labels.push_back(sp.label);
      m.albedo.push_back(sp.albedo);
      g.w_chest.push_back(sp.w_chest);
      g.w_abdomen.push_back(sp.w_abdomen);
      g.w_twist.push_back(sp.w_twist);
    }
  }
  const int cmax = closed ? C : C - 1;
  for (int r = 0; r + 1 < R; ++r) {
    for (int c = 0; c < cmax; ++c) {
      const int a = r * C + c, b = r * C + (c + 1) % C, d = a + C, e = b + C;
      m.faces.emplace_back(a, b, d);  // (+x) x (+y): outward at the front
      m.faces.emplace_back(b, e, d);
    }
  }
  return g;
}

BodyMesh Phantom::deform(const Grid& g, double phase, double twist_deg) const {
  BodyMesh m;
  deform(g, phase, twist_deg, m);
  return m;
}

void Phantom::deform(const Grid& g, double phase, double twist_deg, BodyMesh& m) const {
  m.vertices.assign(g.rest.vertices.begin(), g.rest.vertices.end());
  m.normals.assign(g.rest.normals.begin(), g.rest.normals.end());
  m.faces.assign(g.rest.faces.begin(), g.rest.faces.end());
  m.labels.assign(g.rest.labels.begin(), g.rest.labels.end());
  m.albedo.assign(g.rest.albedo.begin(), g.rest.albedo.end());
  const double breath = 0.5 * std::sin(phase);
  const double twist = twist_deg * kPi / 180.0;
  // The twist weight depends on the height alone, so a grid row shares one rotation: it is
  // made again only when the weight changes.
  double R_weight = -1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3f n = m.normals[i];
    const double d =
        breath * (breathing_.chest_mm * g.w_chest[i] + breathing_.abdomen_mm * g.w_abdomen[i]);
    Eigen::Vector3d p = m.vertices[i].cast<double>() + d * n.cast<double>();
    if (g.w_twist[i] > 0 && twist != 0.0) {
      if (g.w_twist[i] != R_weight) {
        R = Eigen::AngleAxisd(twist * g.w_twist[i], Eigen::Vector3d::UnitY()).toRotationMatrix();
        R_weight = g.w_twist[i];
      }
      p = R * p;
      m.normals[i] = (R * n.cast<double>()).cast<float>();
    }
    m.vertices[i] = p.cast<float>();
  }
}

BodyMesh Phantom::pose(const BodyState& s) const {
  BodyMesh m;
  pose(s, m);
  return m;
}

void Phantom::pose(const BodyState& s, BodyMesh& m) const {
  deform(render_grid_, s.breathing_phase, s.twist_deg, m);
  m.append(head_);
  m.append(arm(0, s));
  m.append(arm(1, s));
  m.append(leg(0, s));
  m.append(leg(1, s));
}

namespace {

std::vector<double> reference_thetas(int cols) {
  std::vector<double> thetas(static_cast<std::size_t>(cols));
  const double span = 100.0 * kPi / 180.0;  // ±100° about the anterior direction
  for (int c = 0; c < cols; ++c)
    thetas[static_cast<std::size_t>(c)] = -span + 2 * span * c / (cols - 1);
  return thetas;
}

double signed_volume(const std::vector<Eigen::Vector3f>& v, const Eigen::Vector3i& f) {
  return v[f[0]].cast<double>().dot(v[f[1]].cast<double>().cross(v[f[2]].cast<double>())) / 6.0;
}

}  // namespace

BodyMesh Phantom::reference_surface(double breathing_phase, double twist_deg, int rows,
                                    int cols) const {
  return deform(build_grid(torso_rows(0.50 * H_, 0.85 * H_, rows), reference_thetas(cols), false),
                breathing_phase, twist_deg);
}

std::array<Phantom::BreastTruth, 2> Phantom::breast_truth(double breathing_phase, double twist_deg,
                                                          int rows, int cols) const {
  // The same grid with and without the breasts: the two surfaces differ only over the breasts,
  // so the volume between them is the sum of their triangles' signed volumes' difference there
  // (the rest cancels). The grid's rows and columns do not depend on the breasts. "There" is
  // every triangle with a vertex the breast moved, not only the label's: the breathing moves a
  // vertex along its normal, which the breast tilts a little beyond its edge, and a patch whose
  // rim moves makes the sum depend on the origin.
  Phantom wall = *this;
  wall.breasts_ = false;
  const std::vector<double> ys = torso_rows(0.50 * H_, 0.85 * H_, rows);
  const std::vector<double> thetas = reference_thetas(cols);
  const Grid with_grid = build_grid(ys, thetas, false);
  const Grid wall_grid = wall.build_grid(ys, thetas, false);
  const BodyMesh with = deform(with_grid, breathing_phase, twist_deg);
  const BodyMesh without = wall.deform(wall_grid, breathing_phase, twist_deg);
  std::array<BreastTruth, 2> out;
  const int C = cols;
  for (int side = 0; side < 2; ++side) {
    BreastTruth& t = out[static_cast<std::size_t>(side)];
    if (p_.treatment != Treatment::None && (p_.treated_both || p_.treated_left == (side == 0)))
      t.treatment = p_.treatment;
    // The breast's own region on the chest (where torso_point displaces it), not its label:
    // the shoulder cap's label takes over a breast's upper-outer edge on a narrow chest.
    std::vector<char> region(with.vertices.size(), 0);
    for (std::size_t i = 0; i < region.size(); ++i) {
      const Eigen::Vector3f& q = wall_grid.rest.vertices[i];
      double areola = 0.0;
      bool in = false;
      breast_height(side, q.x(), q.y(), areola, in);
      region[i] = in && std::cos(thetas[i % static_cast<std::size_t>(cols)]) > 0.05;
    }
    const auto moved = [&](int i) {
      const auto k = static_cast<std::size_t>(i);
      return (wall_grid.rest.vertices[k].x() > 0.0f) == (side == 0) &&
             (with.vertices[k] - without.vertices[k]).norm() > 1e-4f;
    };
    for (const auto& f : with.faces) {
      if (!moved(f[0]) && !moved(f[1]) && !moved(f[2])) continue;
      t.volume_mm3 += signed_volume(with.vertices, f) - signed_volume(without.vertices, f);
    }
    // The nipple: the vertex over the chest point (x_n, y_n) the breast is built around.
    const BreastParams& b = side == 0 ? p_.breast_left : p_.breast_right;
    const double xn = (side == 0 ? 1.0 : -1.0) * p_.inter_nipple_mm / 2.0;
    const double yn = y_bust_ - b.nipple_drop_mm;
    double best = std::numeric_limits<double>::infinity();
    std::vector<std::size_t> edge;
    for (std::size_t i = 0; i < with.vertices.size(); ++i) {
      if (!region[i]) continue;
      const Eigen::Vector3f& q = wall_grid.rest.vertices[i];
      const double d = (q.x() - xn) * (q.x() - xn) + (q.y() - yn) * (q.y() - yn);
      if (d < best) {
        best = d;
        t.nipple = with.vertices[i].cast<double>();
      }
      const int r = static_cast<int>(i) / C, c = static_cast<int>(i) % C;
      const bool on_edge = [&] {
        for (const auto& [dr, dc] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= rows || cc >= C) return true;
          if (!region[static_cast<std::size_t>(rr) * C + cc]) return true;
        }
        return false;
      }();
      if (on_edge) edge.push_back(i);
    }
    // The edge in order around it, by the angle about its centre on the chest (x, y).
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const std::size_t i : edge) centre += without.vertices[i].head<2>().cast<double>();
    if (!edge.empty()) centre /= static_cast<double>(edge.size());
    std::sort(edge.begin(), edge.end(), [&](std::size_t a, std::size_t c2) {
      const Eigen::Vector2d pa = without.vertices[a].head<2>().cast<double>() - centre;
      const Eigen::Vector2d pc = without.vertices[c2].head<2>().cast<double>() - centre;
      return std::atan2(pa.y(), pa.x()) < std::atan2(pc.y(), pc.x());
    });
    t.fold_y_mm = std::numeric_limits<double>::infinity();
    for (const std::size_t i : edge) {
      t.base.push_back(without.vertices[i].cast<double>());
      t.fold_y_mm = std::min(t.fold_y_mm, t.base.back().y());
    }
  }
  return out;
}

Eigen::Vector3d Phantom::sternal_notch() const { return torso_point(y_neck_base_, 0.0).p; }

}  // namespace tb::gt
