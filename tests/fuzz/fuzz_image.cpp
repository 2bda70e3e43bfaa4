// The image decoders: depth PNG (in memory, with and without an expected size), colour image,
// mask and label PNG. The first byte picks the reader.
#include <opencv2/core.hpp>
#include <vector>

#include "pipeline/io/images.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int TB_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  unsigned which = 0;
  if (!tb::fuzz::take_selector(data, size, 5, which)) return 0;
  using namespace tb;
  const cv::Size kinect(640, 480);
  static const char* kNames[] = {"depth.png", "depth.png", "color.img", "mask.png", "label.png"};
  const auto f = fuzz::write_input(kNames[which], data, size);
  fuzz::expect_clean_refusal(f, [&] {
    switch (which) {
      case 0:
        io::decode_depth_png(std::vector<unsigned char>(data, data + size), f);
        break;
      case 1:
        io::decode_depth_png(std::vector<unsigned char>(data, data + size), f, kinect);
        break;
      case 2:
        io::read_color_image(f);
        break;
      case 3:
        io::read_mask_png(f);
        break;
      default:
        io::read_label_png(f);
        break;
    }
  });
  return 0;
}
