// ground_truth/breasts.yaml's reader (pipeline/model/clinical.hpp): a file reads with its
// optional treatment, and a treatment it does not know is the file's error naming the key.
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/model/clinical.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::model {
namespace {

std::string side(const std::string& name, const std::string& treatment) {
  return name + ":\n  volume_mm3: 250000\n  nipple: [95, 0, 60]\n  fold_height_mm: 1100\n" +
         treatment + "  base:\n    - [40, -50, 0]\n    - [150, -50, 0]\n    - [95, 60, 0]\n";
}

TEST(BreastsTruth, ReadsTheTreatmentAndRefusesAnUnknownOne) {
  tb::testing::TempDir dir;
  const auto file = dir / "breasts.yaml";
  const auto write = [&](const std::string& left_treatment) {
    std::ofstream(file) << "up: [0, 1, 0]\nsternal_notch: [0, 150, 20]\n"
                        << side("left", left_treatment) << side("right", "");
  };
  write("  treatment: lumpectomy\n");
  const BreastsTruth t = read_breasts_truth(file);
  EXPECT_EQ(t.sides[0].treatment, "lumpectomy");
  EXPECT_EQ(t.sides[1].treatment, "none");  // the key is optional
  EXPECT_EQ(t.sides[0].base.size(), 3u);
  write("  treatment: radiotherapy\n");
  try {
    read_breasts_truth(file);
    ADD_FAILURE() << "no error";
  } catch (const io::DatasetError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("breasts.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("left.treatment"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace tb::model
