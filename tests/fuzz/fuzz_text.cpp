// The plain-text readers, by the first byte: 0 a 4x4 transform, 1 frames.csv (the frame truth),
// 2 a reference scan as OBJ, 3 as STL (ASCII or binary), 4 a calibration of any kind
// `import --calibration` takes (OpenCV FileStorage, ROS camera_info, dataset v1's).
#include <string>

#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/layouts.hpp"
#include "pipeline/io/transform_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int TB_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  unsigned which = 0;
  if (!tb::fuzz::take_selector(data, size, 5, which)) return 0;
  static const char* const kNames[] = {"T.txt", "frames.csv", "scan.obj", "scan.stl",
                                       "camera.yaml"};
  // OpenCV's FileStorage parser is OpenCV's, not instrumented here, and not robust to every
  // input (torsobench turns its exceptions into the file's error): the calibrations it would
  // read are left out (docs/hardening.md).
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (which == 4 &&
      (text.rfind("%YAML", 0) == 0 || text.find("opencv-matrix") != std::string::npos))
    return 0;
  const auto f = tb::fuzz::write_input(kNames[which], data, size);
  tb::fuzz::expect_clean_refusal(f, [&] {
    switch (which) {
      case 0:
        tb::io::read_transform_txt(f);
        break;
      case 1:
        tb::io::read_frame_truth(f);
        break;
      case 2:
      case 3:
        tb::io::read_reference_scan(f);
        break;
      default:
        tb::io::read_any_calibration(f);
    }
  });
  return 0;
}
