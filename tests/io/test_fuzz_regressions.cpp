// Every input that a fuzz target once found (tests/fuzz/regressions/<target>/, minimised) is
// replayed through the same target code that libFuzzer runs: a crash, an exception other than a
// file's error, or a broken promise aborts this test, and a hang runs into ctest's timeout.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int fuzz_ply_entry(const std::uint8_t*, std::size_t);
extern "C" int fuzz_yaml_entry(const std::uint8_t*, std::size_t);
extern "C" int fuzz_text_entry(const std::uint8_t*, std::size_t);
extern "C" int fuzz_image_entry(const std::uint8_t*, std::size_t);
extern "C" int fuzz_deflate_entry(const std::uint8_t*, std::size_t);

namespace {

namespace fs = std::filesystem;

struct Target {
  const char* name;
  int (*entry)(const std::uint8_t*, std::size_t);
};

class FuzzRegressions : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzRegressions, ReplayWithoutAFinding) {
  const fs::path dir = fs::path(TORSOBENCH_FUZZ_REGRESSIONS) / GetParam().name;
  std::size_t replayed = 0;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      std::ifstream in(e.path(), std::ios::binary);
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
      SCOPED_TRACE(e.path().string());
      EXPECT_EQ(GetParam().entry(bytes.data(), bytes.size()), 0);
      ++replayed;
    }
  }
  // An empty input and a one-byte one reach every target's early exits.
  const std::uint8_t one[1] = {0};
  EXPECT_EQ(GetParam().entry(one, 0), 0);
  EXPECT_EQ(GetParam().entry(one, 1), 0);
  RecordProperty("replayed", static_cast<int>(replayed));
}

TEST(FuzzRegressions, TheFolderIsFoundAndHoldsTheFindings) {
  // Without this a wrong path would replay nothing and pass.
  EXPECT_TRUE(fs::is_regular_file(fs::path(TORSOBENCH_FUZZ_REGRESSIONS) / "ply" /
                                  "element_without_properties"));
}

INSTANTIATE_TEST_SUITE_P(EveryTarget, FuzzRegressions,
                         ::testing::Values(Target{"ply", fuzz_ply_entry},
                                           Target{"yaml", fuzz_yaml_entry},
                                           Target{"text", fuzz_text_entry},
                                           Target{"image", fuzz_image_entry},
                                           Target{"deflate", fuzz_deflate_entry}),
                         [](const auto& case_info) { return std::string(case_info.param.name); });

}  // namespace
