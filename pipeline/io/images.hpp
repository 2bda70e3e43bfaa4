#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tb::io {

// Image readers that validate: every failure is a DatasetError naming the file.
// `expected` (width x height), when given, must match the image size.

// 16-bit single-channel PNG, millimetres (times the calibration's depth unit), 0 = no data.
cv::Mat read_depth_png(const std::filesystem::path& file,
                       std::optional<cv::Size> expected = std::nullopt);
// 8-bit color image (PNG or JPEG), returned as BGR CV_8UC3.
cv::Mat read_color_image(const std::filesystem::path& file,
                         std::optional<cv::Size> expected = std::nullopt);
// 8-bit single-channel mask, values 0 or 255 only; returned as CV_8UC1.
cv::Mat read_mask_png(const std::filesystem::path& file,
                      std::optional<cv::Size> expected = std::nullopt);
// 8-bit single-channel label image (values are ground_truth::BodyPart codes).
cv::Mat read_label_png(const std::filesystem::path& file,
                       std::optional<cv::Size> expected = std::nullopt);

// DEFLATE level 1..12 (libdeflate): 1 is fast and still shrinks a noisy depth frame to about a
// fifth. 0 (or less): the run encoder of deflate.hpp, fastest, for images of long runs.
void write_depth_png(const std::filesystem::path& file, const cv::Mat& depth_mm,
                     int png_compression = 1);
// Writes PNG or JPEG by the file's extension; jpeg_quality 0..100.
void write_color_image(const std::filesystem::path& file, const cv::Mat& bgr,
                       int jpeg_quality = 95);
void write_mask_png(const std::filesystem::path& file, const cv::Mat& mask);
// Label images are written by the run encoder (deflate.hpp).
void write_label_png(const std::filesystem::path& file, const cv::Mat& labels);

// Images larger than this a side are refused by their header, before decoding (and so are
// calibrations declaring them).
inline constexpr int kMaxImageSide = 8192;

// Whole file as bytes; DatasetError when missing or unreadable.
std::vector<unsigned char> read_file_bytes(const std::filesystem::path& file);

// Decodes a 16-bit depth PNG already in memory (the hot path of depth reading).
cv::Mat decode_depth_png(const std::vector<unsigned char>& bytes,
                         const std::filesystem::path& file_for_errors,
                         std::optional<cv::Size> expected = std::nullopt);

}  // namespace tb::io
