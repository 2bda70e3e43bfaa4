// The plain-text readers: a 4x4 transform (first byte even) and frames.csv, the frame truth.
#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/transform_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int TB_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  unsigned which = 0;
  if (!tb::fuzz::take_selector(data, size, 2, which)) return 0;
  const bool transform = which == 0;
  const auto f = tb::fuzz::write_input(transform ? "T.txt" : "frames.csv", data, size);
  tb::fuzz::expect_clean_refusal(f, [&] {
    if (transform) {
      tb::io::read_transform_txt(f);
    } else {
      tb::io::read_frame_truth(f);
    }
  });
  return 0;
}
