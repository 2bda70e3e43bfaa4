// Each registration method on a fixed pair of clouds: the front of a phantom torso (about 28,000
// points) against itself moved by 4° and 6.9 mm (tests/support/torso_cloud), default profile.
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

BENCHMARK_CAPTURE(BM_Method, M1, std::string("M1"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Method, M2, std::string("M2"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Method, M3, std::string("M3"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Method, M4, std::string("M4"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Method, M5, std::string("M5"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Method, SYM, std::string("SYM"))->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
