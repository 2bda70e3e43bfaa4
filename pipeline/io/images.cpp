#include "pipeline/io/images.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/io/deflate.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/yaml_util.hpp"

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
    case 0:
      return "grayscale";
    case 2:
      return "RGB";
    case 3:
      return "palette";
    case 4:
      return "grayscale+alpha";
    case 6:
      return "RGBA";
    default:
      return "unknown";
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

// The size a JPEG declares in its first start-of-frame marker (SOF0..SOF15 but DHT, JPG, DAC);
// {0, 0} when there is none before the data ends.
cv::Size jpeg_declared_size(const std::vector<unsigned char>& b) {
  std::size_t at = 2;
  while (at + 9 < b.size()) {
    if (b[at] != 0xFF) return {};
    const unsigned marker = b[at + 1];
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // TEM, RSTn, SOI: no length
      at += 2;
      continue;
    }
    const std::size_t len = (static_cast<std::size_t>(b[at + 2]) << 8) | b[at + 3];
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      return {(b[at + 7] << 8) | b[at + 8], (b[at + 5] << 8) | b[at + 6]};
    }
    if (len < 2) return {};
    at += 2 + len;
  }
  return {};
}

// An image is refused by the size its header declares, before any pixel memory is allocated:
// 1..kMaxImageSide a side, and the calibration's size when one is expected.
void check_declared_size(cv::Size declared, std::optional<cv::Size> expected,
                         const std::filesystem::path& file) {
  if (declared.width <= 0 || declared.height <= 0 || declared.width > kMaxImageSide ||
      declared.height > kMaxImageSide) {
    throw DatasetError(file, "image header declares " + std::to_string(declared.width) + "x" +
                                 std::to_string(declared.height) + ", outside 1.." +
                                 std::to_string(kMaxImageSide) + " a side");
  }
  if (expected && declared != *expected) {
    throw DatasetError(file, "image is " + std::to_string(declared.width) + "x" +
                                 std::to_string(declared.height) + ", expected " +
                                 std::to_string(expected->width) + "x" +
                                 std::to_string(expected->height) + " (from the calibration)");
  }
}

cv::Mat decode_checked(const std::vector<unsigned char>& bytes, int flags,
                       const std::filesystem::path& file,
                       std::optional<cv::Size> expected = std::nullopt) {
  if (bytes.empty()) throw DatasetError(file, "image file is empty");
  if (is_png(bytes)) {
    if (!png_complete(bytes))
      throw DatasetError(file, "PNG is truncated (no IEND chunk at the end)");
    if (std::memcmp(bytes.data() + 12, "IHDR", 4) != 0) {
      throw DatasetError(file, "malformed PNG: the first chunk is not IHDR");
    }
    const PngHeader h = png_header(bytes);
    check_declared_size({h.width, h.height}, expected, file);
  } else if (is_jpeg(bytes)) {
    if (!jpeg_complete(bytes))
      throw DatasetError(file, "JPEG is truncated (no end-of-image marker)");
    const cv::Size declared = jpeg_declared_size(bytes);
    if (declared == cv::Size()) {
      throw DatasetError(file, "JPEG has no frame header (SOF marker)");
    }
    check_declared_size(declared, expected, file);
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

void write_bytes(const std::filesystem::path& file, const std::vector<unsigned char>& buf) {
  errno = 0;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
  out.close();
  if (!out) throw DatasetError(file, "write failed: " + errno_text());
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
  write_bytes(file, buf);
}

cv::Mat read_8bit_single(const std::filesystem::path& file, std::optional<cv::Size> expected,
                         const char* what) {
  const auto bytes = read_file_bytes(file);
  if (!is_png(bytes)) throw DatasetError(file, std::string(what) + " must be a PNG");
  const cv::Mat m = decode_checked(bytes, cv::IMREAD_UNCHANGED, file, expected);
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
    throw DatasetError(file,
                       std::filesystem::exists(file, ec) ? "cannot be read" : "file is missing");
  }
  const auto size = in.tellg();
  if (size < 0) throw DatasetError(file, "cannot be read");
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), size);
  if (!in) throw DatasetError(file, "cannot be read");
  return bytes;
}

cv::Mat decode_depth_png(const std::vector<unsigned char>& bytes, const std::filesystem::path& file,
                         std::optional<cv::Size> expected) {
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
  const cv::Mat m = decode_checked(bytes, cv::IMREAD_UNCHANGED, file, expected);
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
      throw DatasetError(
          file, "color image must be 8-bit, found " + std::to_string(h.bit_depth) + "-bit");
    }
  }
  const cv::Mat m = decode_checked(bytes, cv::IMREAD_COLOR, file, expected);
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

// A grayscale PNG (8 or 16 bits) written directly: one IDAT chunk holding the rows under the
// SUB filter, compressed by libdeflate (level 1..12) or, at level 0, by the run encoder of
// deflate.hpp (label images). OpenCV's encoder runs libpng's adaptive filtering
// (all five filters tried on every row) through zlib; on a noisy 640x480 depth frame that took
// ~8 ms, where this takes ~3.5 ms and comes out ~20 % smaller (SUB suits depth rows better than
// UP). Any PNG decoder reads the result.
void put_be32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
}

void put_chunk(std::vector<unsigned char>& out, const char type[4], const unsigned char* data,
               std::size_t n) {
  put_be32(out, static_cast<std::uint32_t>(n));
  const std::size_t at = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + n);
  put_be32(out, libdeflate_crc32(0, out.data() + at, n + 4));
}

// zlib stream of `raw` by libdeflate at `level` (1..12) into `packed`; returns its size.
std::size_t libdeflate_compress(const std::vector<unsigned char>& raw, int level,
                                std::vector<unsigned char>& packed) {
  // One compressor per thread, kept from frame to frame (it holds ~1 MB of tables).
  struct Compressor {
    int level = 0;
    std::unique_ptr<libdeflate_compressor, void (*)(libdeflate_compressor*)> c{
        nullptr, libdeflate_free_compressor};
  };
  thread_local Compressor compressor;
  level = std::clamp(level, 1, 12);
  if (!compressor.c || compressor.level != level) {
    compressor.c.reset(libdeflate_alloc_compressor(level));
    compressor.level = level;
    if (!compressor.c) throw std::runtime_error("libdeflate: cannot create a compressor");
  }
  libdeflate_compressor* c = compressor.c.get();
  packed.resize(libdeflate_zlib_compress_bound(c, raw.size()));
  const std::size_t n =
      libdeflate_zlib_compress(c, raw.data(), raw.size(), packed.data(), packed.size());
  if (n == 0) throw std::runtime_error("libdeflate: compression failed");
  return n;
}

std::vector<unsigned char> encode_gray_png(const cv::Mat& m, int level) {
  const int bytes_per_sample = m.depth() == CV_16U ? 2 : 1;
  const auto W = static_cast<std::size_t>(m.cols);
  const std::size_t stride = 1 + W * static_cast<std::size_t>(bytes_per_sample);
  thread_local std::vector<unsigned char> raw, packed;
  raw.resize(stride * static_cast<std::size_t>(m.rows));
  for (int y = 0; y < m.rows; ++y) {
    unsigned char* r = raw.data() + stride * static_cast<std::size_t>(y);
    r[0] = 1;  // SUB: each byte minus the byte one sample to its left
    if (bytes_per_sample == 2) {
      const auto* p = m.ptr<std::uint16_t>(y);
      std::uint16_t left = 0;
      for (std::size_t x = 0; x < W; ++x) {
        const std::uint16_t v = p[x];
        r[1 + 2 * x] = static_cast<unsigned char>((v >> 8) - (left >> 8));  // big-endian samples
        r[2 + 2 * x] = static_cast<unsigned char>((v & 0xFF) - (left & 0xFF));
        left = v;
      }
    } else {
      const auto* p = m.ptr<std::uint8_t>(y);
      std::uint8_t left = 0;
      for (std::size_t x = 0; x < W; ++x) {
        r[1 + x] = static_cast<unsigned char>(p[x] - left);
        left = p[x];
      }
    }
  }
  std::size_t n = 0;
  if (level <= 0) {
    packed.clear();
    zlib_compress_runs(raw.data(), raw.size(), packed);
    n = packed.size();
  } else {
    n = libdeflate_compress(raw, level, packed);
  }

  std::vector<unsigned char> out(std::begin(kPngSignature), std::end(kPngSignature));
  out.reserve(8 + 25 + n + 12 + 12);
  std::vector<unsigned char> ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(m.cols));
  put_be32(ihdr, static_cast<std::uint32_t>(m.rows));
  ihdr.insert(ihdr.end(), {static_cast<unsigned char>(8 * bytes_per_sample), 0 /* grayscale */,
                           0 /* deflate */, 0 /* adaptive filtering */, 0 /* no interlace */});
  put_chunk(out, "IHDR", ihdr.data(), ihdr.size());
  put_chunk(out, "IDAT", packed.data(), n);
  put_chunk(out, "IEND", nullptr, 0);
  return out;
}

void write_gray_png(const std::filesystem::path& file, const cv::Mat& m, int level) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::vector<unsigned char> buf;
  try {
    buf = encode_gray_png(m, level);  // row by row: any stride
  } catch (const std::exception& e) {
    throw DatasetError(file, e.what());
  }
  write_bytes(file, buf);
}

}  // namespace

void write_depth_png(const std::filesystem::path& file, const cv::Mat& depth_mm,
                     int png_compression) {
  if (depth_mm.type() != CV_16UC1)
    throw DatasetError(file, "depth image to write must be CV_16UC1");
  write_gray_png(file, depth_mm, png_compression);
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
  write_gray_png(file, labels, 0);  // long runs: the run encoder
}

}  // namespace tb::io
