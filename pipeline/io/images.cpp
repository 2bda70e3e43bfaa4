#include "pipeline/io/images.hpp"

#include <png.h>

#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/io/errors.hpp"

namespace tb::io {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

bool is_png(const std::vector<unsigned char>& b) {
  return b.size() >= 8 && std::memcmp(b.data(), kPngSignature, 8) == 0;
}
bool is_jpeg(const std::vector<unsigned char>& b) {
  return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}

// A complete PNG ends with the IEND chunk; decoders may accept a truncated stream silently.
bool png_complete(const std::vector<unsigned char>& b) {
  static constexpr unsigned char kIend[8] = {0, 0, 0, 0, 'I', 'E', 'N', 'D'};
  return b.size() >= 8 + 25 + 12 && std::memcmp(b.data() + b.size() - 12, kIend, 8) == 0;
}
// A complete JPEG ends with the EOI marker (libjpeg pads a truncated image with grey instead).
bool jpeg_complete(const std::vector<unsigned char>& b) {
  std::size_t n = b.size();
  while (n > 2 && b[n - 1] == 0x00) --n;  // some writers pad with zeros
  return n >= 4 && b[n - 2] == 0xFF && b[n - 1] == 0xD9;
}

struct PngHeader {
  int width = 0;
  int height = 0;
  int bit_depth = 0;
  int color_type = 0;
};

PngHeader png_header(const std::vector<unsigned char>& b) {
  auto be32 = [&](std::size_t at) {
    return static_cast<int>((static_cast<unsigned>(b[at]) << 24) | (b[at + 1] << 16) |
                            (b[at + 2] << 8) | b[at + 3]);
  };
  PngHeader h;
  h.width = be32(16);
  h.height = be32(20);
  h.bit_depth = b[24];
  h.color_type = b[25];
  return h;
}

const char* png_color_name(int color_type) {
  switch (color_type) {
    case 0: return "grayscale";
    case 2: return "RGB";
    case 3: return "palette";
    case 4: return "grayscale+alpha";
    case 6: return "RGBA";
    default: return "unknown";
  }
}

void check_size(const cv::Mat& m, std::optional<cv::Size> expected,
                const std::filesystem::path& file) {
  if (expected && m.size() != *expected) {
    throw DatasetError(file, "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                                 ", expected " + std::to_string(expected->width) + "x" +
                                 std::to_string(expected->height) + " (from the calibration)");
  }
}

cv::Mat decode_checked(const std::vector<unsigned char>& bytes, int flags,
                       const std::filesystem::path& file) {
  if (bytes.empty()) throw DatasetError(file, "image file is empty");
  if (is_png(bytes)) {
    if (!png_complete(bytes)) throw DatasetError(file, "PNG is truncated (no IEND chunk at the end)");
  } else if (is_jpeg(bytes)) {
    if (!jpeg_complete(bytes)) throw DatasetError(file, "JPEG is truncated (no end-of-image marker)");
  } else {
    throw DatasetError(file, "not a PNG or JPEG image (unrecognised signature)");
  }
  cv::Mat m;
  try {
    m = cv::imdecode(bytes, flags);
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty()) throw DatasetError(file, "image cannot be decoded (corrupt data)");
  return m;
}

void write_image(const std::filesystem::path& file, const cv::Mat& m,
                 const std::vector<int>& params) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::vector<unsigned char> buf;
  bool ok = false;
  try {
    ok = cv::imencode(file.extension().string(), m, buf, params);
  } catch (const cv::Exception& e) {
    throw DatasetError(file, std::string("cannot encode image: ") + e.what());
  }
  if (!ok) throw DatasetError(file, "cannot encode image");
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
  if (!out) throw DatasetError(file, "write failed");
}

cv::Mat read_8bit_single(const std::filesystem::path& file, std::optional<cv::Size> expected,
                         const char* what) {
  const auto bytes = read_file_bytes(file);
  if (!is_png(bytes)) throw DatasetError(file, std::string(what) + " must be a PNG");
  const cv::Mat m = decode_checked(bytes, cv::IMREAD_UNCHANGED, file);
  if (m.type() != CV_8UC1) {
    throw DatasetError(file, std::string(what) + " must be an 8-bit single-channel PNG");
  }
  check_size(m, expected, file);
  return m;
}

}  // namespace

std::vector<unsigned char> read_file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) {
    std::error_code ec;
    throw DatasetError(file, std::filesystem::exists(file, ec) ? "cannot be read" : "file is missing");
  }
  const auto size = in.tellg();
  if (size < 0) throw DatasetError(file, "cannot be read");
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), size);
  if (!in) throw DatasetError(file, "cannot be read");
  return bytes;
}

cv::Mat decode_depth_png(const std::vector<unsigned char>& bytes,
                         const std::filesystem::path& file, std::optional<cv::Size> expected) {
  if (!is_png(bytes)) {
    throw DatasetError(file, bytes.empty() ? "image file is empty"
                                           : "depth frame is not a PNG (unrecognised signature)");
  }
  if (bytes.size() >= 33) {
    const PngHeader h = png_header(bytes);
    if (h.bit_depth != 16 || h.color_type != 0) {
      throw DatasetError(file, "depth PNG must be 16-bit grayscale, found " +
                                   std::to_string(h.bit_depth) + "-bit " +
                                   png_color_name(h.color_type));
    }
  }
  const cv::Mat m = decode_checked(bytes, cv::IMREAD_UNCHANGED, file);
  if (m.type() != CV_16UC1) throw DatasetError(file, "depth PNG must be 16-bit single-channel");
  check_size(m, expected, file);
  return m;
}

cv::Mat read_depth_png(const std::filesystem::path& file, std::optional<cv::Size> expected) {
  return decode_depth_png(read_file_bytes(file), file, expected);
}

cv::Mat read_color_image(const std::filesystem::path& file, std::optional<cv::Size> expected) {
  const auto bytes = read_file_bytes(file);
  if (is_png(bytes) && bytes.size() >= 33) {
    const PngHeader h = png_header(bytes);
    if (h.bit_depth != 8) {
      throw DatasetError(file, "color image must be 8-bit, found " + std::to_string(h.bit_depth) +
                                   "-bit");
    }
  }
  const cv::Mat m = decode_checked(bytes, cv::IMREAD_COLOR, file);
  check_size(m, expected, file);
  return m;
}

cv::Mat read_mask_png(const std::filesystem::path& file, std::optional<cv::Size> expected) {
  cv::Mat m = read_8bit_single(file, expected, "mask");
  const int nonbinary = cv::countNonZero((m != 0) & (m != 255));
  if (nonbinary > 0) {
    throw DatasetError(file, "mask must hold only 0 and 255; " + std::to_string(nonbinary) +
                                 " pixels have other values");
  }
  return m;
}

cv::Mat read_label_png(const std::filesystem::path& file, std::optional<cv::Size> expected) {
  return read_8bit_single(file, expected, "label image");
}

namespace {

// 16-bit grayscale PNG through libpng with one fixed row filter. OpenCV's encoder leaves
// libpng's adaptive filtering on, which tries all five filters on every row: for noisy depth
// that costs ~3x the time for a few percent of size. PNG stores 16-bit samples big-endian.
std::vector<unsigned char> encode_depth_png(const cv::Mat& m, int level) {
  std::vector<unsigned char> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng: cannot create a writer");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng: encoding failed");
  }
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep data, png_size_t n) {
        auto* v = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(p));
        v->insert(v->end(), data, data + n);
      },
      nullptr);
  png_set_IHDR(png, info, static_cast<png_uint_32>(m.cols), static_cast<png_uint_32>(m.rows), 16,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  png_set_compression_level(png, level);
  png_write_info(png, info);
  png_set_swap(png);  // host little-endian -> PNG big-endian
  for (int r = 0; r < m.rows; ++r) {
    png_write_row(png, const_cast<png_bytep>(m.ptr<unsigned char>(r)));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace

void write_depth_png(const std::filesystem::path& file, const cv::Mat& depth_mm,
                     int png_compression) {
  if (depth_mm.type() != CV_16UC1) throw DatasetError(file, "depth image to write must be CV_16UC1");
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::vector<unsigned char> buf;
  try {
    buf = encode_depth_png(depth_mm.isContinuous() ? depth_mm : depth_mm.clone(), png_compression);
  } catch (const std::exception& e) {
    throw DatasetError(file, e.what());
  }
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
  if (!out) throw DatasetError(file, "write failed");
}

void write_color_image(const std::filesystem::path& file, const cv::Mat& bgr, int jpeg_quality) {
  if (bgr.type() != CV_8UC3) throw DatasetError(file, "color image to write must be CV_8UC3");
  const std::string ext = file.extension().string();
  if (ext == ".jpg" || ext == ".jpeg") {
    write_image(file, bgr, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
  } else {
    write_image(file, bgr, {cv::IMWRITE_PNG_COMPRESSION, 1});
  }
}

void write_mask_png(const std::filesystem::path& file, const cv::Mat& mask) {
  if (mask.type() != CV_8UC1) throw DatasetError(file, "mask to write must be CV_8UC1");
  write_image(file, mask, {cv::IMWRITE_PNG_COMPRESSION, 3});
}

void write_label_png(const std::filesystem::path& file, const cv::Mat& labels) {
  if (labels.type() != CV_8UC1) throw DatasetError(file, "label image to write must be CV_8UC1");
  // Long runs of one value: zlib's run-length strategy is as small and the fastest.
  write_image(file, labels, {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE});
}

}  // namespace tb::io
