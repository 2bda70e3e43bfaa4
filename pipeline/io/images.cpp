#include "pipeline/io/images.hpp"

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

void write_depth_png(const std::filesystem::path& file, const cv::Mat& depth_mm,
                     int png_compression) {
  if (depth_mm.type() != CV_16UC1) throw DatasetError(file, "depth image to write must be CV_16UC1");
  write_image(file, depth_mm, {cv::IMWRITE_PNG_COMPRESSION, png_compression});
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
  write_image(file, labels, {cv::IMWRITE_PNG_COMPRESSION, 3});
}

}  // namespace tb::io
