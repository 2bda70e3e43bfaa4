// Each registered method (the C++ ones and the YAML ones of the core) on a fixed pair of clouds:
// the front of a phantom torso (about 28,000 points) against itself moved by 4° and 6.9 mm
// (tests/support/torso_cloud), default profile.
#include <benchmark/benchmark.h>

#include "pipeline/registration/method.hpp"
#include "tests/support/torso_cloud.hpp"

namespace {

void BM_Method(benchmark::State& state, const std::string& name) {
  const auto& target = tb::testing::phantom_torso_front();
  const auto source = tb::testing::moved_cloud(target, tb::testing::known_torso_motion());
  const auto method = tb::reg::make_method(name, tb::reg::MethodConfig{});
  int iterations = 0;
  for (auto _ : state) {
    const auto r = method->align(source, target, Eigen::Matrix4d::Identity());
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.T_target_source);
  }
  state.counters["icp_iterations"] = iterations;
}

}  // namespace

// Every registered method: the C++ ones and the YAML ones of the core.
int main(int argc, char** argv) {
  for (const auto& info : tb::reg::registered_methods()) {
    benchmark::RegisterBenchmark(("BM_Method/" + info.name).c_str(), BM_Method, info.name)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
