#include "ground_truth/kinect_model.hpp"

#include <algorithm>
#include <cmath>

#include "ground_truth/math_util.hpp"

namespace tb::gt {
namespace {

// The angle between a unit normal and a unit ray.
double incidence(const Eigen::Vector3f& normal, const Eigen::Vector3f& ray) {
  const double c = std::clamp(static_cast<double>(std::abs(normal.dot(ray))), 0.0, 1.0);
  // acos by Abramowitz & Stegun 4.4.45 (|error| <= 6.7e-5 rad): plenty for a noise model, and
  // several times cheaper than std::acos on every pixel.
  return std::sqrt(1.0 - c) * (1.5707288 + c * (-0.2121144 + c * (0.0742610 - 0.0187293 * c)));
}

int round_int(double x) { return static_cast<int>(std::floor(x + 0.5)); }

// Whether the depths of two neighbours make a depth edge: both valid, and farther apart than
// max(edge_jump_mm, 4 % of the nearer). No branches, so that loops over a row vectorise.
std::uint8_t is_edge(float a, float b, float jump_mm) {
  const float jump = std::max(jump_mm, 0.04f * std::min(a, b));
  return static_cast<std::uint8_t>((a > 0.0f) & (b > 0.0f) & (std::abs(a - b) > jump));
}

}  // namespace

SensorParams SensorParams::noise_free() {
  SensorParams p;
  p.quantisation = p.axial_noise = p.lateral_noise = p.projector_shadow = p.edge_band = false;
  p.flying_pixels = p.grazing_dropout = p.speckle_holes = false;
  return p;
}

double SensorParams::axial_sigma_mm(double z_mm, double theta) const {
  const double z = z_mm / 1000.0;
  double s = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
  const double th = std::min(theta, 89.0 * kPi / 180.0);
  if (th > 60.0 * kPi / 180.0)
    s += 0.0001 * th * th / (std::sqrt(z) * (kPi / 2 - th) * (kPi / 2 - th));
  return axial_scale * s * 1000.0;
}

double SensorParams::depth_sigma_mm(double z_mm, double theta) const {
  const double axial = axial_noise ? axial_sigma_mm(z_mm, theta) : 0.0;
  const double step =
      quantisation ? z_mm * z_mm / (subpixel_steps * baseline_mm * disparity_focal_px) : 0.0;
  return std::sqrt(axial * axial + step * step / 12.0 + 1.0 / 12.0);  // + rounding to 1 mm
}

cv::Mat simulate_depth(const RenderOutput& seen, const io::DepthRayTable& rays, double focal_px,
                       const SensorParams& p, Rng& rng) {
  const int W = seen.width, H = seen.height;
  const std::size_t N = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  // Per-thread scratch buffers, reused from frame to frame; the loops below work on raw
  // pointers so that byte stores into the masks do not force reloads of the other arrays.
  thread_local std::vector<float> z_buf, z2_buf, theta_buf;
  thread_local std::vector<std::uint8_t> invalid_buf, shadow_buf;
  z_buf.assign(seen.z.begin(), seen.z.end());
  theta_buf.resize(N);
  z2_buf.resize(N);
  invalid_buf.assign(N, 0);
  shadow_buf.assign(N, 0);
  float* z = z_buf.data();
  float* theta = theta_buf.data();
  std::uint8_t* invalid = invalid_buf.data();
  std::uint8_t* shadow = shadow_buf.data();
  const auto jump_mm = static_cast<float>(p.edge_jump_mm);
  // The incidence everywhere (an empty pixel's zero normal gives a harmless value) and then
  // zero where nothing is seen: no branch, so the loop vectorises.
  const Eigen::Vector3f* normal = seen.normal.data();
  const Eigen::Vector3f* ray = &rays.unit_ray(0, 0);
  for (std::size_t k = 0; k < N; ++k) {
    const auto th = static_cast<float>(incidence(normal[k], ray[k]));
    theta[k] = z[k] > 0.0f ? th : 0.0f;
  }

  // Lateral noise: resample through a smooth random displacement field (σL per pixel). A shift
  // of a pixel or two only matters near depth edges (Nguyen et al. measured σL there), so only
  // pixels within 4 px of an edge are resampled; elsewhere the shift would move along a smooth
  // surface and is left to the axial noise.
  if (p.lateral_noise) {
    thread_local std::vector<std::uint8_t> near_edge_buf, edge_buf;
    near_edge_buf.assign(N, 0);
    edge_buf.resize(N);
    std::uint8_t* near_edge = near_edge_buf.data();
    std::uint8_t* edge_at = edge_buf.data();
    // Where an edge starts (to the right or below): the depth jumps, or the data begins or
    // ends.
    auto edge_between = [jump_mm](float a, float b) {
      return static_cast<std::uint8_t>(((a > 0.0f) != (b > 0.0f)) | is_edge(a, b, jump_mm));
    };
    for (int v = 0; v < H; ++v) {
      const float* zr = z + seen.index(0, v);
      std::uint8_t* er = edge_at + seen.index(0, v);
      if (v + 1 < H) {
        const float* below = zr + W;
        for (int u = 0; u + 1 < W; ++u)
          er[u] = edge_between(zr[u], zr[u + 1]) | edge_between(zr[u], below[u]);
        er[W - 1] = edge_between(zr[W - 1], below[W - 1]);
      } else {
        for (int u = 0; u + 1 < W; ++u) er[u] = edge_between(zr[u], zr[u + 1]);
        er[W - 1] = 0;
      }
    }
    constexpr int kReach = 4;
    for (int v = 0; v < H; ++v) {
      const std::uint8_t* er = edge_at + seen.index(0, v);
      for (int u = 0; u < W; ++u) {
        if (!er[u]) continue;
        for (int y = std::max(0, v - kReach); y <= std::min(H - 1, v + kReach + 1); ++y) {
          std::fill(near_edge + seen.index(std::max(0, u - kReach), y),
                    near_edge + seen.index(std::min(W - 1, u + kReach + 1), y) + 1,
                    std::uint8_t{1});
        }
      }
    }
    const int cell = std::max(1, p.lateral_cell_px);
    const int gw = W / cell + 2, gh = H / cell + 2;
    std::vector<float> gx(static_cast<std::size_t>(gw * gh)), gy(gx.size());
    for (std::size_t i = 0; i < gx.size(); ++i) {
      gx[i] = rng.fast_normal();
      gy[i] = rng.fast_normal();
    }
    // The resampled values, gathered from the unchanged image and then written: only the pixels
    // near an edge move.
    struct Moved {
      std::uint32_t k;
      float z, theta;
    };
    thread_local std::vector<Moved> moved;
    moved.clear();
    // Bilinear interpolation of unit nodes has a mean variance of (2/3)²; 1.5 restores unit σ.
    constexpr float kNorm = 1.5f;
    const float inv_cell = 1.0f / static_cast<float>(cell);
    const auto lateral_scale = static_cast<float>(p.lateral_scale);
    for (int v = 0; v < H; ++v) {
      const float fy = static_cast<float>(v) * inv_cell;
      const int iy = static_cast<int>(fy);
      const float ay = fy - static_cast<float>(iy);
      const float* gx0 = gx.data() + iy * gw;
      const float* gy0 = gy.data() + iy * gw;
      const std::uint8_t* nr = near_edge + seen.index(0, v);
      for (int u = 0; u < W; ++u) {
        if (!nr[u]) continue;
        const std::size_t k = seen.index(u, v);
        const float fx = static_cast<float>(u) * inv_cell;
        const int ix = static_cast<int>(fx);
        const float ax = fx - static_cast<float>(ix);
        const float ox = (1 - ay) * ((1 - ax) * gx0[ix] + ax * gx0[ix + 1]) +
                         ay * ((1 - ax) * gx0[ix + gw] + ax * gx0[ix + gw + 1]);
        const float oy = (1 - ay) * ((1 - ax) * gy0[ix] + ax * gy0[ix + 1]) +
                         ay * ((1 - ax) * gy0[ix + gw] + ax * gy0[ix + gw + 1]);
        const float th = theta[k];
        const float sigma =
            lateral_scale * (0.8f + 0.035f * th / std::max(0.02f, 1.5707963f - th)) * kNorm;
        const int su = std::clamp(floor_int(static_cast<float>(u) + sigma * ox + 0.5f), 0, W - 1);
        const int sv = std::clamp(floor_int(static_cast<float>(v) + sigma * oy + 0.5f), 0, H - 1);
        const std::size_t src = seen.index(su, sv);
        if (src != k) moved.push_back({static_cast<std::uint32_t>(k), z[src], theta[src]});
      }
    }
    for (const Moved& m : moved) {
      z[m.k] = m.z;
      theta[m.k] = m.theta;
    }
  }

  for (std::size_t k = 0; k < N; ++k) invalid[k] = z[k] <= 0.0f;

  // Projector shadow, row by row: the largest disparity (nearest surface) that reaches each
  // projector column lights it; points of smaller disparity on that column are in shadow.
  if (p.projector_shadow) {
    const float fb = static_cast<float>(focal_px * p.baseline_mm);
    const int margin = static_cast<int>(std::ceil(fb / std::max(1.0, p.min_range_mm))) + 2;
    thread_local std::vector<float> lit, disp;  // max disparity per projector column; per pixel
    lit.assign(static_cast<std::size_t>(W + margin + 2), 0.0f);
    disp.assign(static_cast<std::size_t>(W), 0.0f);
    float* L = lit.data() + margin;  // L[c] for c in [-margin, W + 1]
    float* D = disp.data();
    for (int v = 0; v < H; ++v) {
      std::fill(lit.begin(), lit.end(), 0.0f);
      const float* zr = z + static_cast<std::size_t>(v) * W;
      float d_far = INFINITY;
      for (int u = 0; u < W; ++u) {  // the division always, on a safe value: the row vectorises
        const bool valid = zr[u] > 0.0f;
        const float d = fb / (valid ? zr[u] : 1.0f);
        D[u] = valid ? d : 0.0f;
      }
      for (int u = 0; u < W; ++u) {
        if (D[u] > 0.0f) d_far = std::min(d_far, D[u]);
      }
      // Only a surface nearer than the row's farthest one by the shadow tolerance can shadow
      // anything: the rest (most of the wall) need not be splatted.
      const float can_shadow =
          std::isfinite(d_far) ? d_far * (1.0f + std::max(15.0f * d_far / fb, 0.015f)) : 0.0f;
      // Splat each continuous stretch of surface between neighbouring pixels into projector space.
      for (int u = 0; u + 1 < W; ++u) {
        const float d0 = D[u];
        if (d0 <= 0.0f) continue;
        // d1 below is d0 or D[u + 1]: when neither is near enough, the edge test is not needed.
        if (std::max(d0, D[u + 1]) <= can_shadow) continue;
        const float p0 = static_cast<float>(u) - d0;
        float d1 = d0, p1 = p0;
        if (D[u + 1] > 0.0f && !is_edge(zr[u], zr[u + 1], jump_mm)) {
          d1 = D[u + 1];
          p1 = static_cast<float>(u + 1) - d1;
        }
        if (std::max(d0, d1) <= can_shadow) continue;
        const float lo = std::min(p0, p1), hi = std::max(p0, p1);
        const int a = std::max(ceil_int(lo), -margin);
        const int b = std::min(floor_int(hi), W);
        const float slope = hi > lo ? (d1 - d0) / (p1 - p0) : 0.0f;
        for (int c = a; c <= b; ++c)
          L[c] = std::max(L[c], d0 + slope * (static_cast<float>(c) - p0));
      }
      std::uint8_t* sr = shadow + static_cast<std::size_t>(v) * W;
      for (int u = 0; u < W; ++u) {
        const float d = D[u];
        if (d <= 0.0f) continue;
        const int c = floor_int(static_cast<float>(u) - d + 0.5f);
        if (c < -margin || c > W) continue;
        // Shadowed when something at least max(15 mm, 1.5 %) nearer lights this column.
        const float tol = d * std::max(15.0f / zr[u], 0.015f);
        if (L[c] > d + tol) sr[u] = 1;
      }
    }
    // Recover the far end of each horizontal shadow run (the side away from the occluder).
    const int recover = static_cast<int>(std::lround(p.shadow_recovered_px));
    for (int v = 0; v < H; ++v) {
      int u = 0;
      while (u < W) {
        if (!shadow[seen.index(u, v)]) {
          ++u;
          continue;
        }
        const int a = u;
        while (u < W && shadow[seen.index(u, v)]) ++u;
        const int b = u - 1;
        const float left = a > 0 ? z[seen.index(a - 1, v)] : 0.0f;
        const float right = b + 1 < W ? z[seen.index(b + 1, v)] : 0.0f;
        const bool occluder_right = right > 0.0f && (left <= 0.0f || right < left);
        for (int i = 0; i < recover && a + i <= b; ++i) {
          shadow[seen.index(occluder_right ? a + i : b - i, v)] = 0;
        }
      }
    }
    for (std::size_t k = 0; k < N; ++k) invalid[k] |= shadow[k];
  }

  // Depth edges: the far side loses a band (the correlation window straddles two surfaces);
  // the near side gets flying pixels between the two depths.
  if (p.edge_band || p.flying_pixels) {
    float* z_edge = z2_buf.data();
    std::copy(z, z + N, z_edge);
    // One depth edge between (u0, v0) and (u0 + du, v0 + dv).
    auto edge = [&](int u0, int v0, int du, int dv, double band_scale) {
      const std::size_t k0 = seen.index(u0, v0), k1 = seen.index(u0 + du, v0 + dv);
      const bool first_near = z[k0] < z[k1];
      const int sign = first_near ? 1 : -1;  // direction from the edge into the far side
      const int far_u = first_near ? u0 + du : u0, far_v = first_near ? v0 + dv : v0;
      if (p.edge_band) {
        const int w = static_cast<int>(
            std::lround(band_scale * rng.uniform(p.edge_band_min_px, p.edge_band_max_px)));
        for (int i = 0; i < w; ++i) {
          const int x = far_u + sign * du * i, y = far_v + sign * dv * i;
          if (x < 0 || y < 0 || x >= W || y >= H) break;
          invalid[seen.index(x, y)] = 1;
        }
      }
      if (p.flying_pixels && rng.chance(p.flying_probability)) {
        const std::size_t near_k = first_near ? k0 : k1, far_k = first_near ? k1 : k0;
        z_edge[near_k] =
            z[near_k] + static_cast<float>(rng.uniform(0.1, 0.7)) * (z[far_k] - z[near_k]);
      }
    };
    // Along rows, then along columns (the window is as tall; the measured bands are per row,
    // hence half the width), each edge drawing its random numbers in that order. The vertical
    // edges are found in memory order and then visited column by column: walking the image
    // down its columns directly cost a cache miss per pixel.
    // Each row's edges are flagged first (a loop that vectorises), then visited.
    thread_local std::vector<std::uint8_t> flags_buf;
    flags_buf.resize(static_cast<std::size_t>(W));
    std::uint8_t* flags = flags_buf.data();
    for (int v = 0; v < H; ++v) {
      const float* zr = z + seen.index(0, v);
      for (int u = 0; u + 1 < W; ++u) flags[u] = is_edge(zr[u], zr[u + 1], jump_mm);
      for (int u = 0; u + 1 < W; ++u) {
        if (flags[u]) edge(u, v, 1, 0, 1.0);
      }
    }
    thread_local std::vector<std::uint32_t> vertical;  // u * H + v: sorted, the column order
    vertical.clear();
    for (int v = 0; v + 1 < H; ++v) {
      const float* zr = z + seen.index(0, v);
      const float* below = zr + W;
      for (int u = 0; u < W; ++u) flags[u] = is_edge(zr[u], below[u], jump_mm);
      for (int u = 0; u < W; ++u) {
        if (flags[u])
          vertical.push_back(static_cast<std::uint32_t>(u) * static_cast<std::uint32_t>(H) +
                             static_cast<std::uint32_t>(v));
      }
    }
    std::sort(vertical.begin(), vertical.end());
    for (const std::uint32_t e : vertical) {
      edge(static_cast<int>(e / static_cast<std::uint32_t>(H)),
           static_cast<int>(e % static_cast<std::uint32_t>(H)), 0, 1, 0.5);
    }
    z_buf.swap(z2_buf);
    z = z_buf.data();
  }

  const float z_max = *std::max_element(z, z + N);  // z is final from here on

  // Dropout at grazing incidence.
  if (p.grazing_dropout) {
    const float a0 = static_cast<float>(p.grazing_start_deg * kPi / 180.0);
    const double a1 = p.grazing_end_deg * kPi / 180.0;
    for (std::size_t k = 0; k < N; ++k) {
      if (!invalid[k] && theta[k] > a0 && rng.chance(smoothstep(a0, a1, theta[k]))) invalid[k] = 1;
    }
  }

  // Speckle holes: small blobs (1–4 px), denser with distance. Seeds are drawn by thinning: a
  // geometric skip at the largest rate in the frame, accepted with the local rate's share.
  if (p.speckle_holes) {
    constexpr double kMeanBlob = 2.5;
    auto rate = [&](float depth) {
      const double r = depth / p.speckle_reference_mm;
      const double frac = p.speckle_exponent == 4.0
                              ? p.speckle_fraction * (r * r) * (r * r)
                              : p.speckle_fraction * std::pow(r, p.speckle_exponent);
      return std::min(0.5, frac / kMeanBlob);
    };
    const double p_max = z_max > 0.0f ? rate(z_max) : 0.0;
    const int du[4][4] = {{0, 0, 0, 0}, {0, 1, 1, 1}, {0, 1, 0, 1}, {0, 1, 0, -1}};
    const int dv[4][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 1, 1}, {0, 0, 1, 0}};
    const double log_q = p_max > 0.0 ? std::log1p(-p_max) : 0.0;
    std::size_t k = 0;
    while (p_max > 0.0) {
      k += static_cast<std::size_t>(std::floor(std::log(std::max(1e-300, rng.uniform())) / log_q));
      if (k >= N) break;
      if (z[k] > 0.0f && rng.uniform() * p_max < rate(z[k])) {
        const int u = static_cast<int>(k % static_cast<std::size_t>(W)),
                  v = static_cast<int>(k / static_cast<std::size_t>(W));
        const int shape = rng.uniform_int(0, 3);
        for (int i = 0; i < 4; ++i) {
          const int x = u + du[shape][i], y = v + dv[shape][i];
          if (x >= 0 && y >= 0 && x < W && y < H) invalid[seen.index(x, y)] = 1;
        }
      }
      ++k;
    }
  }

  // Axial noise in disparity, quantisation to 1/8 px, back to depth; range limits. (One
  // division per pixel: the noise and the quantisation work on 1/z.)
  cv::Mat out(H, W, CV_16UC1, cv::Scalar(0));
  const double bf = p.baseline_mm * p.disparity_focal_px;
  const double steps = p.subpixel_steps, inv_steps = 1.0 / p.subpixel_steps;
  const double theta60 = 60.0 * kPi / 180.0;
  const double base_scale = p.axial_scale * 1000.0;
  if (p.axial_noise && p.quantisation) {
    // The common case through two tables: the noise's sigma in disparity for each millimetre of
    // depth (incidence up to 60°; beyond, the full model), and the depth of each disparity step.
    thread_local std::vector<float> sigma_px;
    thread_local std::vector<std::uint16_t> step_depth;
    sigma_px.resize(static_cast<std::size_t>(std::ceil(std::max(0.0f, z_max))) + 2);
    for (std::size_t d = 1; d < sigma_px.size(); ++d) {
      const double zm = static_cast<double>(d) * 0.001 - 0.4;
      sigma_px[d] = static_cast<float>(base_scale * (0.0012 + 0.0019 * zm * zm) * bf /
                                       (static_cast<double>(d) * d));
    }
    step_depth.resize(4096);
    step_depth[0] = 0;
    for (std::size_t q = 1; q < step_depth.size(); ++q) {
      const double depth = bf * steps / static_cast<double>(q);
      step_depth[q] = depth < p.min_range_mm || depth > p.max_range_mm
                          ? 0
                          : static_cast<std::uint16_t>(round_int(depth));
    }
    const auto fbf = static_cast<float>(bf), fsteps = static_cast<float>(steps);
    const auto t60 = static_cast<float>(theta60);
    for (int v = 0; v < H; ++v) {
      auto* row = out.ptr<std::uint16_t>(v);
      for (int u = 0; u < W; ++u) {
        const std::size_t k = seen.index(u, v);
        if (invalid[k]) continue;
        const float depth = z[k];
        const float d0 = fbf / depth;
        const float sigma =
            theta[k] > t60
                ? static_cast<float>(p.axial_sigma_mm(depth, theta[k]) * bf) / (depth * depth)
                : sigma_px[static_cast<std::size_t>(depth + 0.5f)];
        const int q = floor_int((d0 + rng.fast_normal() * sigma) * fsteps + 0.5f);
        if (q <= 0) continue;
        if (static_cast<std::size_t>(q) < step_depth.size()) {
          row[u] = step_depth[static_cast<std::size_t>(q)];
        } else {
          const double dd = bf * steps / q;
          if (dd >= p.min_range_mm && dd <= p.max_range_mm)
            row[u] = static_cast<std::uint16_t>(round_int(dd));
        }
      }
    }
    return out;
  }
  for (int v = 0; v < H; ++v) {
    auto* row = out.ptr<std::uint16_t>(v);
    for (int u = 0; u < W; ++u) {
      const std::size_t k = seen.index(u, v);
      if (invalid[k]) continue;
      double depth = z[k];
      if (p.axial_noise || p.quantisation) {
        const double inv = 1.0 / depth;
        double d = bf * inv;
        if (p.axial_noise) {
          const double zm = depth * 0.001 - 0.4;
          const double sigma = theta[k] > theta60 ? p.axial_sigma_mm(depth, theta[k])
                                                  : base_scale * (0.0012 + 0.0019 * zm * zm);
          d += rng.fast_normal() * sigma * bf * inv * inv;
        }
        if (p.quantisation) d = std::floor(d * steps + 0.5) * inv_steps;
        if (d <= 0.0) continue;
        depth = bf / d;
      }
      if (depth < p.min_range_mm || depth > p.max_range_mm) continue;
      row[u] = static_cast<std::uint16_t>(round_int(depth));
    }
  }
  return out;
}

}  // namespace tb::gt
