// The YAML loaders: the input's first byte picks the loader, the rest is the file. The sweep
// file's and the stages' readers are left out: they validate against every stage's parameters
// and the registered methods, which links the whole pipeline, PCL's registration code with it,
// into the fuzz build (minutes of compilation); their YAML goes through the same
// load_yaml_file and checked accessors as the others.
#include <iterator>

#include "pipeline/io/annotations.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/landmarks.hpp"
#include "pipeline/model/clinical.hpp"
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

// What the first byte picks: the file the input becomes and the loader that reads it.
struct Loader {
  const char* file;
  void (*load)(const std::filesystem::path&);
};
const Loader kLoaders[] = {
    {"ds/dataset.yaml",
     [](const std::filesystem::path& f) { tb::io::read_dataset_info(f.parent_path()); }},
    {"patient.yaml", [](const std::filesystem::path& f) { tb::io::read_patient_info(f); }},
    {"calibration.yaml", [](const std::filesystem::path& f) { tb::io::read_calibration(f); }},
    {"poses.yaml", [](const std::filesystem::path& f) { tb::io::read_pose_annotations(f); }},
    {"scenario.yaml", [](const std::filesystem::path& f) { tb::scenarios::load_scenario(f); }},
    {"baseline.yaml", [](const std::filesystem::path& f) { tb::reports::check_run(run_dir(), f); }},
    {"landmarks.yaml", [](const std::filesystem::path& f) { tb::io::read_landmarks(f); }},
    {"breasts.yaml", [](const std::filesystem::path& f) { tb::model::read_breasts_truth(f); }},
};

}  // namespace

extern "C" int TB_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  unsigned which = 0;
  if (!tb::fuzz::take_selector(data, size, static_cast<unsigned>(std::size(kLoaders)), which))
    return 0;
  const Loader& l = kLoaders[which];
  const auto f = tb::fuzz::write_input(l.file, data, size);
  tb::fuzz::expect_clean_refusal(f, [&] { l.load(f); });
  return 0;
}
