#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/io/annotations.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/frames.hpp"

namespace tb::io {

inline const std::vector<std::string> kDepthExtensions = {".png"};
inline const std::vector<std::string> kColorExtensions = {".png", ".jpg", ".jpeg"};

// One patient of a dataset: metadata, calibration and frame listings are read when it is opened
// (and validated); images and annotations are read on demand, so a 600-frame patient never needs
// all of its images in memory. Every failure is a DatasetError naming the file.
class Patient {
 public:
  static Patient open(const std::filesystem::path& dataset_dir, const std::string& id);

  const std::string& id() const { return id_; }
  const PatientPaths& paths() const { return paths_; }
  const PatientInfo& info() const { return info_; }
  const Calibration& calibration() const { return calibration_; }
  const std::vector<FrameRef>& depth_frames() const { return depth_; }
  const std::vector<FrameRef>& color_frames() const { return color_; }
  cv::Size depth_size() const { return {calibration_.depth.width, calibration_.depth.height}; }
  cv::Size color_size() const { return {calibration_.color.width, calibration_.color.height}; }

  // Index into depth_frames() of a depth frame id, or nullopt.
  std::optional<std::size_t> depth_index(std::int64_t frame_id) const;

  cv::Mat read_depth(std::size_t index) const;  // CV_16UC1, size checked
  // Frames [first, first + count) decoded in parallel (OpenMP): the way to stream a whole
  // sequence in chunks at the speed of all cores without holding it all in memory.
  std::vector<cv::Mat> read_depth_range(std::size_t first, std::size_t count) const;
  cv::Mat read_color(std::size_t index) const;  // CV_8UC3 BGR, size checked

  bool has_pose_annotations() const;
  PoseAnnotations read_pose_annotations() const;
  bool has_mask(const std::string& name) const;
  cv::Mat read_mask(const std::string& name) const;  // size checked against the depth frames

 private:
  Patient() : paths_(std::filesystem::path()) {}

  std::string id_;
  PatientPaths paths_;
  PatientInfo info_;
  Calibration calibration_;
  std::vector<FrameRef> depth_;
  std::vector<FrameRef> color_;
};

}  // namespace tb::io
