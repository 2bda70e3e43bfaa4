// Model-to-reference distances at the sizes of the thesis's data: 200k points each way.
#include <benchmark/benchmark.h>

#include "eval/distances.hpp"
#include "tests/support/surfaces.hpp"

namespace {

using tb::testing::TestMesh;

// ~200k vertices (448² = 200,704) and ~400k triangles per surface.
const TestMesh& reference() {
  static const TestMesh m = tb::testing::bumpy_surface(448, 200.0);
  return m;
}
const TestMesh& model() {
  static const TestMesh m = [] {
    TestMesh s = tb::testing::bumpy_surface(448, 199.0);
    for (auto& v : s.vertices) v.z() += 1.5f;
    return s;
  }();
  return m;
}

void BM_DistancesBothDirections(benchmark::State& state, tb::eval::TargetKind kind) {
  const auto& ref = reference();
  const auto& mod = model();
  tb::eval::DistanceOptions o;
  o.target = kind;
  for (auto _ : state) {
    const auto c =
        tb::eval::compare_surfaces({ref.vertices, ref.faces}, {mod.vertices, mod.faces}, o);
    benchmark::DoNotOptimize(c.hausdorff_mm);
  }
  state.counters["points_each"] = static_cast<double>(ref.vertices.size());
}
BENCHMARK_CAPTURE(BM_DistancesBothDirections, cloud_to_cloud, tb::eval::TargetKind::Cloud)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_DistancesBothDirections, cloud_to_mesh, tb::eval::TargetKind::Mesh)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
