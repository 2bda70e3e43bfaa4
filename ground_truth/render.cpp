#include "ground_truth/render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "ground_truth/math_util.hpp"

namespace tb::gt {

void RenderOutput::reset(int w, int h) {
  width = w;
  height = h;
  base_ = nullptr;
  mark_clean();
  const auto n = static_cast<std::size_t>(w) * h;
  z.assign(n, 0.0f);
  normal.assign(n, Eigen::Vector3f::Zero());
  label.assign(n, 0);
  albedo.assign(n, {0, 0, 0});
}

void RenderOutput::reset_to(const RenderOutput& o) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "normals must be packed");
  // By memcpy per channel: a vector of Eigen vectors is otherwise copied element by element.
  auto copy = [&](std::size_t from, std::size_t n) {
    std::memcpy(z.data() + from, o.z.data() + from, n * sizeof(float));
    std::memcpy(static_cast<void*>(normal.data() + from), o.normal.data() + from,
                n * sizeof(Eigen::Vector3f));
    std::memcpy(label.data() + from, o.label.data() + from, n);
    std::memcpy(albedo.data() + from, o.albedo.data() + from, n * sizeof(albedo[0]));
  };
  if (base_ != &o || width != o.width || height != o.height) {
    width = o.width;
    height = o.height;
    z.resize(o.z.size());
    normal.resize(o.normal.size());
    label.resize(o.label.size());
    albedo.resize(o.albedo.size());
    copy(0, o.z.size());
    base_ = &o;
  } else if (dirty_u1 >= dirty_u0) {
    for (int v = dirty_v0; v <= dirty_v1; ++v)
      copy(index(dirty_u0, v), static_cast<std::size_t>(dirty_u1 - dirty_u0 + 1));
  }
  mark_clean();
}

void RenderOutput::mark_clean() {
  dirty_u0 = dirty_v0 = std::numeric_limits<int>::max();
  dirty_u1 = dirty_v1 = -1;
}

void rasterize(const BodyMesh& mesh, const Eigen::Matrix4d& T, const io::CameraModel& camera,
               RenderOutput& out, bool attributes) {
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = T.topRightCorner<3, 1>().cast<float>();
  const std::size_t n = mesh.vertices.size();
  // Per vertex, reused from call to call: camera-frame position and normal, 1/z, the pixel, and
  // whether it faces the camera and projects. The loops below use raw pointers: the byte
  // stores into the labels would otherwise force reloads of every array.
  thread_local std::vector<Eigen::Vector3f> pc_buf, nc_buf;
  thread_local std::vector<Eigen::Vector2f> px_buf;
  thread_local std::vector<float> wz_buf;
  thread_local std::vector<char> facing_buf, usable_buf;
  pc_buf.resize(n);
  nc_buf.resize(n);
  px_buf.resize(n);
  wz_buf.resize(n);
  facing_buf.resize(n);
  usable_buf.resize(n);
  Eigen::Vector3f* pc = pc_buf.data();
  Eigen::Vector3f* nc = nc_buf.data();
  Eigen::Vector2f* px = px_buf.data();
  float* wz = wz_buf.data();
  char* facing = facing_buf.data();
  char* usable = usable_buf.data();
  for (std::size_t i = 0; i < n; ++i) {
    pc[i] = R * mesh.vertices[i] + t;
    nc[i] = R * mesh.normals[i];
    facing[i] = nc[i].dot(pc[i]) < 0.0f;  // normal towards the camera
    usable[i] = 0;
  }
  // Only the vertices of faces that are not culled go through the lens model (the costly part
  // of this loop): about half of them.
  for (const auto& f : mesh.faces) {
    const auto i0 = static_cast<std::size_t>(f[0]), i1 = static_cast<std::size_t>(f[1]),
               i2 = static_cast<std::size_t>(f[2]);
    if (facing[i0] || facing[i1] || facing[i2]) usable[i0] = usable[i1] = usable[i2] = 1;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!usable[i]) continue;  // no face drawn uses it
    Eigen::Vector2d q;
    usable[i] = pc[i].z() > 1.0f && camera.project_in_model(pc[i].cast<double>(), q);
    px[i] = usable[i] ? q.cast<float>() : Eigen::Vector2f(-1e9f, -1e9f);
    wz[i] = 1.0f / pc[i].z();
  }
  const std::uint8_t* labels = mesh.labels.data();
  const std::array<std::uint8_t, 3>* albedo = mesh.albedo.data();
  const int W = out.width, H = out.height;
  float* Z = out.z.data();
  Eigen::Vector3f* N = out.normal.data();
  std::uint8_t* Lb = out.label.data();
  std::array<std::uint8_t, 3>* Al = out.albedo.data();
  for (const auto& f : mesh.faces) {
    const auto i0 = static_cast<std::size_t>(f[0]), i1 = static_cast<std::size_t>(f[1]),
               i2 = static_cast<std::size_t>(f[2]);
    if (!facing[i0] && !facing[i1] && !facing[i2]) continue;
    if (!usable[i0] || !usable[i1] || !usable[i2]) continue;  // behind or far outside the view
    const Eigen::Vector2f a = px[i0], b = px[i1], c = px[i2];
    const float area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12f) continue;
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x(), b.x(), c.x()}))));
    const int u1 = std::min(W - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}))));
    const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y(), b.y(), c.y()}))));
    const int v1 = std::min(H - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}))));
    if (u0 > u1 || v0 > v1) continue;
    out.dirty_u0 = std::min(out.dirty_u0, u0);
    out.dirty_u1 = std::max(out.dirty_u1, u1);
    out.dirty_v0 = std::min(out.dirty_v0, v0);
    out.dirty_v1 = std::max(out.dirty_v1, v1);
    const float w0z = wz[i0], w1z = wz[i1], w2z = wz[i2];
    const float inv_area = 1.0f / area;
    // Barycentrics as linear functions of the offset from vertex a (small numbers, so no
    // cancellation): l0 = 1 + A0 du + B0 dv, l1 = A1 du + B1 dv.
    const float A0 = (b.y() - c.y()) * inv_area, B0 = (c.x() - b.x()) * inv_area;
    const float A1 = (c.y() - a.y()) * inv_area, B1 = (a.x() - c.x()) * inv_area;
    for (int v = v0; v <= v1; ++v) {
      const float fv = static_cast<float>(v);
      const float dv = fv - a.y();
      const float r0 = 1.0f + B0 * dv, r1 = B1 * dv;
      float* zrow = Z + static_cast<std::size_t>(v) * W;
      for (int u = u0; u <= u1; ++u) {
        const float du = static_cast<float>(u) - a.x();
        const float l0 = A0 * du + r0, l1 = A1 * du + r1;
        const float l2 = 1.0f - l0 - l1;
        // A little overlap along shared edges (the linear form is not exactly antisymmetric
        // between neighbours) so that no pixel falls through the cracks; the z-test sorts it out.
        constexpr float kEps = 1e-4f;
        if (l0 < -kEps || l1 < -kEps || l2 < -kEps) continue;
        const float z = 1.0f / (l0 * w0z + l1 * w1z + l2 * w2z);
        if (zrow[u] != 0.0f && zrow[u] <= z) continue;
        zrow[u] = z;
        if (!attributes) continue;
        const std::size_t k = static_cast<std::size_t>(v) * W + u;
        N[k] = ((l0 * w0z) * nc[i0] + (l1 * w1z) * nc[i1] + (l2 * w2z) * nc[i2]).normalized();
        const std::size_t nearest = l0 >= l1 && l0 >= l2 ? i0 : (l1 >= l2 ? i1 : i2);
        Lb[k] = labels[nearest];
        Al[k] = albedo[nearest];
      }
    }
  }
}

SceneParams sample_scene(Rng& rng, double h) {
  SceneParams s;
  // Below the neck (protocol, appendix A: "mounted to prevent patient identification"): at
  // about 0.62-0.67 of the height, so the top of the view crosses the body near the neck and
  // shoulders, no face is seen, and the chest lies in the top half of the frame for every
  // patient, as thesis §4.3.1.2 takes for granted (at 0.70 a low fold fell below the middle);
  // the view spans the neck to the upper thighs.
  s.camera_height_mm = rng.uniform(0.62, 0.67) * h;
  s.camera_distance_mm = rng.uniform(860.0, 940.0);
  s.camera_pitch_deg = rng.uniform(-2.0, 3.0);
  s.camera_roll_deg = rng.uniform(-1.0, 1.0);
  s.wall_distance_mm = rng.uniform(1800.0, 2500.0);
  for (int c = 0; c < 3; ++c) s.wall_rgb[c] += rng.normal(0.0, 6.0);
  s.light_dir_world =
      Eigen::Vector3d(rng.uniform(-0.6, 0.6), rng.uniform(0.3, 0.8), 0.8).normalized();
  s.ambient = rng.uniform(0.35, 0.5);
  return s;
}

Eigen::Matrix4d T_world_depth_camera(const SceneParams& s) {
  Eigen::Matrix3d base;  // camera x -> world x, camera y (down) -> -y, camera z (forward) -> -z
  base << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const double d2r = kPi / 180.0;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      base *
      Eigen::AngleAxisd(-s.camera_pitch_deg * d2r, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(s.camera_roll_deg * d2r, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(0.0, s.camera_height_mm, s.camera_distance_mm);
  return T;
}

void add_background(const SceneParams& s, const Eigen::Matrix4d& T_camera_world,
                    const io::DepthRayTable& rays, RenderOutput& out) {
  struct Plane {
    Eigen::Vector3d n;  // camera frame, unit
    double d;           // n·X = d
    std::array<std::uint8_t, 3> rgb;
  };
  const Eigen::Matrix3d R = T_camera_world.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_camera_world.topRightCorner<3, 1>();
  auto rgb8 = [](const double rgb[3]) {
    return std::array<std::uint8_t, 3>{static_cast<std::uint8_t>(std::clamp(rgb[0], 0.0, 255.0)),
                                       static_cast<std::uint8_t>(std::clamp(rgb[1], 0.0, 255.0)),
                                       static_cast<std::uint8_t>(std::clamp(rgb[2], 0.0, 255.0))};
  };
  auto plane = [&](const Eigen::Vector3d& n_w, const Eigen::Vector3d& p_w, const double rgb[3]) {
    const Eigen::Vector3d n = R * n_w;
    return Plane{n, n.dot(R * p_w + t), rgb8(rgb)};
  };
  const Plane planes[2] = {plane({0, 0, 1}, {0, 0, -s.wall_distance_mm}, s.wall_rgb),
                           plane({0, 1, 0}, {0, 0, 0}, s.floor_rgb)};
  // The boxes are intersected in the world frame, along the ray from the camera's centre.
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d origin_w = -Rt * t;
  std::vector<std::array<std::uint8_t, 3>> box_rgb;
  for (const SideObject& box : s.objects) box_rgb.push_back(rgb8(box.rgb));
  for (int v = 0; v < out.height; ++v) {
    for (int u = 0; u < out.width; ++u) {
      const Eigen::Vector3d ray = rays.point(u, v, 1.0f).cast<double>();
      const std::size_t k = out.index(u, v);
      const Eigen::Vector3d dir = Rt * ray;  // world origin + z * dir: z is the camera depth,
                                             // as the ray's z component is 1
      for (std::size_t b = 0; b < s.objects.size(); ++b) {
        const SideObject& box = s.objects[b];  // slab test
        double z0 = 0.0, z1 = 1e12;
        int axis = -1;
        bool hit = true;
        for (int a = 0; a < 3 && hit; ++a) {
          if (std::abs(dir[a]) < 1e-12) {
            hit = origin_w[a] >= box.min_corner[a] && origin_w[a] <= box.max_corner[a];
            continue;
          }
          double ta = (box.min_corner[a] - origin_w[a]) / dir[a];
          double tb = (box.max_corner[a] - origin_w[a]) / dir[a];
          if (ta > tb) std::swap(ta, tb);
          if (ta > z0) {
            z0 = ta;
            axis = a;
          }
          z1 = std::min(z1, tb);
          hit = z0 <= z1;
        }
        if (!hit || axis < 0 || (out.z[k] != 0.0f && out.z[k] <= z0)) continue;
        Eigen::Vector3d n_w = Eigen::Vector3d::Zero();
        n_w[axis] = dir[axis] > 0 ? -1.0 : 1.0;
        out.z[k] = static_cast<float>(z0);
        out.normal[k] = (R * n_w).cast<float>();
        out.label[k] = 0;
        out.albedo[k] = box_rgb[b];
      }
      for (const Plane& p : planes) {
        const double denom = p.n.dot(ray);
        if (std::abs(denom) < 1e-9) continue;
        const double z = p.d / denom;  // the ray's z component is 1
        if (z <= 0.0 || (out.z[k] != 0.0f && out.z[k] <= z)) continue;
        out.z[k] = static_cast<float>(z);
        out.normal[k] = (denom < 0 ? p.n : -p.n).cast<float>();
        out.label[k] = 0;
        out.albedo[k] = p.rgb;
      }
    }
  }
}

}  // namespace tb::gt
