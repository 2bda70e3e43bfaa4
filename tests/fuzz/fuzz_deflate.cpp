// The run encoder of label images and the label PNG path: whatever the bytes, the zlib stream
// decodes (libdeflate) to exactly the input, and a label image written and read back is equal.
#include <libdeflate.h>

#include <opencv2/core.hpp>
#include <vector>

#include "pipeline/io/deflate.hpp"
#include "pipeline/io/images.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int TB_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> packed;
  tb::io::zlib_compress_runs(data, size, packed);
  static libdeflate_decompressor* d = libdeflate_alloc_decompressor();
  std::vector<std::uint8_t> back(size + 1);
  std::size_t got = 0;
  if (libdeflate_zlib_decompress(d, packed.data(), packed.size(), back.data(), back.size(), &got) !=
          LIBDEFLATE_SUCCESS ||
      got != size || !std::equal(data, data + size, back.begin())) {
    std::fprintf(stderr, "fuzz finding: the run encoder's stream does not decode to its input\n");
    std::abort();
  }
  if (size >= 2) {
    const int width = 1 + data[0] % 64;
    const int rows = static_cast<int>((size - 1) / static_cast<std::size_t>(width));
    if (rows > 0) {
      cv::Mat labels(rows, width, CV_8UC1, const_cast<std::uint8_t*>(data + 1));
      const auto f = tb::fuzz::scratch() / "label.png";
      tb::io::write_label_png(f, labels);
      const cv::Mat read = tb::io::read_label_png(f);
      if (read.size() != labels.size() || cv::norm(read, labels, cv::NORM_INF) != 0) {
        std::fprintf(stderr, "fuzz finding: a label image does not read back equal\n");
        std::abort();
      }
    }
  }
  return 0;
}
