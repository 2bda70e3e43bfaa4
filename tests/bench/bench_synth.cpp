// The synthetic generator's per-frame stages: rendering and the Kinect sensor model.
#include <benchmark/benchmark.h>

#include "ground_truth/body_params.hpp"
#include "ground_truth/color_model.hpp"
#include "ground_truth/kinect_model.hpp"
#include "ground_truth/phantom.hpp"
#include "ground_truth/render.hpp"
#include "pipeline/io/calibration.hpp"

namespace {

using namespace tb::gt;
namespace io = tb::io;

struct Frame {
  io::Calibration calib = io::kinect_v1_default_calibration();
  io::CameraModel cam{calib.depth};
  io::DepthRayTable rays{cam};
  Rng rng{7};
  BodyParams body = sample_body_params(rng);
  Phantom phantom{body, BreathingParams{}};
  SceneParams scene;
  Eigen::Matrix4d T_depth_world = T_world_depth_camera(scene).inverse();
  BodyMesh mesh = phantom.pose(BodyState{});
  RenderOutput seen, room;
  Frame() {
    scene.camera_height_mm = 0.75 * body.height_mm;
    T_depth_world = T_world_depth_camera(scene).inverse();
    room.reset(640, 480);
    add_background(scene, T_depth_world, rays, room);
    seen = room;
    rasterize(mesh, T_depth_world, cam, seen, true);
  }
};

const Frame& frame() {
  static const Frame f;
  return f;
}

void BM_Rasterize(benchmark::State& state) {
  const Frame& f = frame();
  RenderOutput out;
  for (auto _ : state) {
    out.reset(640, 480);
    rasterize(f.mesh, f.T_depth_world, f.cam, out, state.range(0) != 0);
    benchmark::DoNotOptimize(out.z.data());
  }
}
BENCHMARK(BM_Rasterize)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_Pose(benchmark::State& state) {
  const Frame& f = frame();
  BodyMesh mesh;  // reused, as synth does per thread
  for (auto _ : state) {
    f.phantom.pose(BodyState{}, mesh);
    benchmark::DoNotOptimize(mesh.vertices.data());
  }
}
BENCHMARK(BM_Pose)->Unit(benchmark::kMillisecond);

// Arg: which effect is switched off (-1: none).
void BM_SensorModel(benchmark::State& state) {
  const Frame& f = frame();
  SensorParams p;
  switch (state.range(0)) {
    case 0:
      p.lateral_noise = false;
      break;
    case 1:
      p.projector_shadow = false;
      break;
    case 2:
      p.edge_band = p.flying_pixels = false;
      break;
    case 3:
      p.axial_noise = p.quantisation = false;
      break;
    case 4:
      p.speckle_holes = p.grazing_dropout = false;
      break;
    case 5:
      p = SensorParams::noise_free();
      break;
    default:
      break;
  }
  Rng rng(1);
  for (auto _ : state)
    benchmark::DoNotOptimize(simulate_depth(f.seen, f.rays, f.calib.depth.fx, p, rng).data);
}
BENCHMARK(BM_SensorModel)->DenseRange(-1, 5)->Unit(benchmark::kMillisecond);

// The color camera's shading, noise and blur (on the depth camera's render: same size).
void BM_ShadeColor(benchmark::State& state) {
  const Frame& f = frame();
  Rng rng(1);
  const Eigen::Vector3d light =
      T_world_depth_camera(f.scene).inverse().topLeftCorner<3, 3>() * f.scene.light_dir_world;
  for (auto _ : state)
    benchmark::DoNotOptimize(shade_color(f.seen, light, f.scene.ambient, ColorParams{}, rng).data);
}
BENCHMARK(BM_ShadeColor)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
