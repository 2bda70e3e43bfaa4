#include "pipeline/io/patient.hpp"

#include <algorithm>

#include "pipeline/io/images.hpp"

namespace tb::io {

Patient Patient::open(const std::filesystem::path& dataset_dir, const std::string& id) {
  Patient p;
  p.id_ = id;
  p.paths_ = PatientPaths(dataset_dir / id);
  std::error_code ec;
  if (!std::filesystem::is_directory(p.paths_.root, ec)) {
    throw DatasetError(p.paths_.root, "patient folder is missing");
  }
  p.info_ = read_patient_info(p.paths_.patient_yaml);
  if (p.info_.id != id) {
    throw DatasetError(p.paths_.patient_yaml,
                       "id '" + p.info_.id + "' does not match the folder name '" + id + "'");
  }
  p.calibration_ = read_calibration(p.paths_.calibration_yaml);
  p.depth_ = list_frames(p.paths_.depth_dir, kDepthExtensions);
  p.color_ = list_frames(p.paths_.color_dir, kColorExtensions);
  return p;
}

std::optional<std::size_t> Patient::depth_index(std::int64_t frame_id) const {
  const auto it = std::lower_bound(depth_.begin(), depth_.end(), frame_id,
                                   [](const FrameRef& f, std::int64_t v) { return f.id < v; });
  if (it == depth_.end() || it->id != frame_id) return std::nullopt;
  return static_cast<std::size_t>(it - depth_.begin());
}

cv::Mat Patient::read_depth(std::size_t index) const {
  return read_depth_png(depth_.at(index).path, depth_size());
}

std::vector<cv::Mat> Patient::read_depth_range(std::size_t first, std::size_t count) const {
  if (first > depth_.size() || count > depth_.size() - first) {
    throw std::out_of_range("depth frame range past the end of the sequence");
  }
  std::vector<cv::Mat> frames(count);
  std::vector<std::string> errors(count);
  const auto n = static_cast<long>(count);
#pragma omp parallel for schedule(dynamic, 2)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    try {
      frames[k] = read_depth(first + k);
    } catch (const std::exception& e) {
      errors[k] = e.what();
    }
  }
  // Exceptions cannot leave an OpenMP region: rethrow the first failure, in frame order.
  for (std::size_t k = 0; k < count; ++k) {
    if (!errors[k].empty()) read_depth(first + k);
  }
  return frames;
}

cv::Mat Patient::read_color(std::size_t index) const {
  return read_color_image(color_.at(index).path, color_size());
}

bool Patient::has_pose_annotations() const {
  std::error_code ec;
  return std::filesystem::exists(paths_.poses_yaml, ec);
}

PoseAnnotations Patient::read_pose_annotations() const {
  return tb::io::read_pose_annotations(paths_.poses_yaml);
}

bool Patient::has_mask(const std::string& name) const {
  std::error_code ec;
  return std::filesystem::exists(paths_.mask(name), ec);
}

cv::Mat Patient::read_mask(const std::string& name) const {
  return read_mask_png(paths_.mask(name), depth_size());
}

}  // namespace tb::io
