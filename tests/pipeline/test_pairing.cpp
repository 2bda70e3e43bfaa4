// Frame pairing (thesis §4.2): nearest timestamps within 70 ms, repeats dropped, one color per
// pair.
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/pairing/pairing.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::pairing {
namespace {

TEST(Pairing, NearestColorWithinTheGapOneColorPerPair) {
  // 133 ms would take color 80 (53 ms) but depth 66 is nearer to it (14 ms); 200 ms is 100 ms
  // from its nearest color frame: both rejected.
  const Pairing p = pair_by_timestamp({0, 66, 133, 200}, {}, {10, 80, 300}, {}, PairingParams{});
  ASSERT_EQ(p.pairs.size(), 2u);
  EXPECT_EQ(p.pairs[0].depth_index, 0u);
  EXPECT_EQ(p.pairs[0].color_index, 0u);
  EXPECT_DOUBLE_EQ(p.pairs[0].gap_ms, 10.0);
  EXPECT_EQ(p.pairs[1].depth_index, 1u);
  EXPECT_EQ(p.pairs[1].color_index, 1u);
  EXPECT_EQ(p.report.paired, 2);
  EXPECT_EQ(p.report.rejected, 2);
}

TEST(Pairing, ExactlyTheGapIsAcceptedOneMoreIsNot) {
  EXPECT_EQ(pair_by_timestamp({0}, {}, {70}, {}, PairingParams{}).report.paired, 1);
  EXPECT_EQ(pair_by_timestamp({0}, {}, {71}, {}, PairingParams{}).report.paired, 0);
}

TEST(Pairing, RepeatsAreDroppedOnBothStreams) {
  // Color 1 repeats color 0: depth 1 (at 66) must pair with color 2 (at 120, 54 ms) instead.
  const Pairing p = pair_by_timestamp({0, 66, 133}, {false, false, true}, {0, 66, 120},
                                      {false, true, false}, PairingParams{});
  EXPECT_EQ(p.report.depth_repeats_dropped, 1);
  EXPECT_EQ(p.report.color_repeats_dropped, 1);
  ASSERT_EQ(p.pairs.size(), 2u);
  EXPECT_EQ(p.pairs[1].color_index, 2u);
  PairingParams keep;
  keep.drop_repeats = false;
  EXPECT_EQ(pair_by_timestamp({0, 66, 133}, {false, false, true}, {0, 66, 120},
                              {false, true, false}, keep)
                .report.paired,
            3);
}

TEST(Pairing, IdenticalFilesAreRepeats) {
  tb::testing::TempDir dir;
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    io::FrameRef f;
    f.path = dir / name;
    return f;
  };
  const std::vector<io::FrameRef> frames = {write("a", "image one"), write("b", "image one"),
                                            write("c", "image two"), write("d", "image one")};
  const auto r = repeats_of(file_fingerprints(frames));
  EXPECT_EQ(r,
            (std::vector<bool>{false, true, false, false}));  // only a neighbour's copy is a repeat
  std::vector<io::FrameRef> missing = {frames[0]};
  missing[0].path = dir / "nope";
  EXPECT_THROW(file_fingerprints(missing), io::DatasetError);
}

TEST(Pairing, RejectsABadGap) {
  PairingParams p;
  p.max_gap_ms = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace tb::pairing
