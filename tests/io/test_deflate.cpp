// The run encoder behind the label PNGs (pipeline/io/deflate.hpp): every stream must inflate to
// its input exactly, whatever the data, and runs must cost next to nothing.
#include <gtest/gtest.h>
#include <libdeflate.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "pipeline/io/deflate.hpp"

namespace {

std::vector<std::uint8_t> compress(const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out;
  tb::io::zlib_compress_runs(in.data(), in.size(), out);
  return out;
}

// Inflates with libdeflate, which checks the zlib header, every Huffman code and the Adler-32.
void expect_round_trip(const std::vector<std::uint8_t>& in, const std::string& what) {
  const auto packed = compress(in);
  std::vector<std::uint8_t> back(in.size() + 16);
  std::size_t got = 0;
  libdeflate_decompressor* d = libdeflate_alloc_decompressor();
  const auto rc =
      libdeflate_zlib_decompress(d, packed.data(), packed.size(), back.data(), back.size(), &got);
  libdeflate_free_decompressor(d);
  ASSERT_EQ(rc, LIBDEFLATE_SUCCESS) << what;
  ASSERT_EQ(got, in.size()) << what;
  back.resize(got);
  EXPECT_EQ(back, in) << what;
}

TEST(RunEncoder, InflatesToItsInputForAllKindsOfData) {
  std::mt19937 rng(7);
  // Sizes around the edges: nothing, a single byte, shorter and longer than the longest match
  // (258), and across the 64 KiB block boundary.
  for (const std::size_t n :
       {0, 1, 2, 3, 4, 257, 258, 259, 260, 517, 65535, 65536, 65537, 200003}) {
    std::vector<std::uint8_t> random(n), zeros(n, 0), stripes(n), mixed(n), skewed(n);
    for (std::size_t i = 0; i < n; ++i) {
      random[i] = static_cast<std::uint8_t>(rng());
      stripes[i] = static_cast<std::uint8_t>((i / 300) % 2 ? 9 : 0);
      // Runs of every length from 1 to ~20, of few values.
      mixed[i] = rng() % 4 == 0 ? static_cast<std::uint8_t>(rng() % 5) : (i > 0 ? mixed[i - 1] : 3);
      // One very frequent byte among rare ones: long codes, which must stay within 15 bits.
      skewed[i] = rng() % 1000 == 0 ? static_cast<std::uint8_t>(rng())
                                    : static_cast<std::uint8_t>(i % 2 ? 17 : 200);
    }
    expect_round_trip(random, "random, n=" + std::to_string(n));
    expect_round_trip(zeros, "zeros, n=" + std::to_string(n));
    expect_round_trip(stripes, "stripes, n=" + std::to_string(n));
    expect_round_trip(mixed, "mixed runs, n=" + std::to_string(n));
    expect_round_trip(skewed, "skewed, n=" + std::to_string(n));
  }
  // Fibonacci frequencies give the deepest Huffman trees. Symbols 0..19 occur 1, 2, 3, 5, ...,
  // 10946 times (with the end-of-block symbol's 1, a Fibonacci series), round robin, with a 255
  // between two equal bytes so that no run forms: all literals, in one 64 KiB block, whose
  // unlimited Huffman code would be 19 bits deep. The encoder must cap it at 15.
  std::vector<std::size_t> left = {1, 2};
  while (left.size() < 20) left.push_back(left[left.size() - 1] + left[left.size() - 2]);
  std::vector<std::uint8_t> fib_literals;
  for (bool any = true; any;) {
    any = false;
    for (std::size_t sym = 0; sym < left.size(); ++sym) {
      if (left[sym] == 0) continue;
      if (!fib_literals.empty() && fib_literals.back() == sym) fib_literals.push_back(255);
      fib_literals.push_back(static_cast<std::uint8_t>(sym));
      --left[sym];
      any = true;
    }
  }
  ASSERT_LE(fib_literals.size(), std::size_t{1} << 16);
  expect_round_trip(fib_literals, "Fibonacci frequencies");
}

TEST(RunEncoder, RunsCostAlmostNothing) {
  // A 640x480 label image under the SUB filter is mostly zeros: a silhouette's rows are a zero,
  // a label step, zeros, a step back. 307 KB must shrink below 1 %.
  const int W = 640, H = 480;
  std::vector<std::uint8_t> rows;
  for (int v = 0; v < H; ++v) {
    rows.push_back(1);  // the row's filter byte
    for (int u = 0; u < W; ++u) {
      const bool body = v > 40 && u > 200 + v / 10 && u < 440 - v / 10;
      const bool left_edge = body && u == 201 + v / 10;
      const bool right_edge = !body && u == 440 - v / 10 && v > 40;
      rows.push_back(left_edge ? 3 : right_edge ? static_cast<std::uint8_t>(256 - 3) : 0);
    }
  }
  const auto packed = compress(rows);
  EXPECT_LT(packed.size(), rows.size() / 100) << packed.size() << " bytes";
  expect_round_trip(rows, "label rows");
  // A megabyte of one byte: ~4065 matches of 258 at two or three bits each, plus the headers.
  const std::vector<std::uint8_t> flat(1 << 20, 42);
  EXPECT_LT(compress(flat).size(), 4000u);
}

}  // namespace
