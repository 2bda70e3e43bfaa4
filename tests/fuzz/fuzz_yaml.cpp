// The YAML loaders: the input's first byte picks the loader, the rest is the file. The sweep
// file's and the stages' readers are left out: they validate against every stage's parameters
// and the registered methods, which links the whole pipeline, PCL's registration code with it,
// into the fuzz build (minutes of compilation); their YAML goes through the same
// load_yaml_file and checked accessors as the others.
#include "pipeline/io/annotations.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "reports/check.hpp"
#include "reports/results.hpp"
#include "scenarios/scenario.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

// A run folder with a one-row results.csv, so that a fuzzed baseline is read and applied.
const std::filesystem::path& run_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = tb::fuzz::scratch() / "run";
    std::filesystem::create_directories(d);
    tb::reports::ResultRow row;
    row.set("patient", std::string("P001"));
    row.set("scenario", std::string("S1"));
    row.set("method", std::string("M1"));
    row.set("status", std::string("ok"));
    row.set("mean_ref_to_model_mm", 3.0);
    std::ofstream(d / "results.csv")
        << tb::reports::results_header_line() << tb::reports::results_line(row);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int TB_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t which = data[0] % 6;
  ++data;
  --size;
  using namespace tb;
  switch (which) {
    case 0: {
      const auto f = fuzz::write_input("ds/dataset.yaml", data, size);
      fuzz::expect_clean_refusal(f, [&] { io::read_dataset_info(f.parent_path()); });
      break;
    }
    case 1: {
      const auto f = fuzz::write_input("patient.yaml", data, size);
      fuzz::expect_clean_refusal(f, [&] { io::read_patient_info(f); });
      break;
    }
    case 2: {
      const auto f = fuzz::write_input("calibration.yaml", data, size);
      fuzz::expect_clean_refusal(f, [&] { io::read_calibration(f); });
      break;
    }
    case 3: {
      const auto f = fuzz::write_input("poses.yaml", data, size);
      fuzz::expect_clean_refusal(f, [&] { io::read_pose_annotations(f); });
      break;
    }
    case 4: {
      const auto f = fuzz::write_input("scenario.yaml", data, size);
      fuzz::expect_clean_refusal(f, [&] { scenarios::load_scenario(f); });
      break;
    }
    default: {
      const auto f = fuzz::write_input("baseline.yaml", data, size);
      fuzz::expect_clean_refusal(f, [&] { reports::check_run(run_dir(), f); });
      break;
    }
  }
  return 0;
}
