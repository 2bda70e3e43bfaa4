#include "pipeline/io/inspect.hpp"

#include <algorithm>
#include <functional>

#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/frames.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/landmarks.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"

namespace tb::io {
namespace {

// Runs `f`, turning a DatasetError into a collected problem. Returns whether it succeeded.
bool collect(std::vector<Problem>& problems, const std::function<void()>& f) {
  try {
    f();
    return true;
  } catch (const DatasetError& e) {
    problems.push_back(to_problem(e));
  }
  return false;
}

bool file_exists(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::exists(p, ec);
}

StreamSummary summarize(const std::vector<FrameRef>& frames) {
  StreamSummary s;
  s.frames = frames.size();
  if (!frames.empty()) {
    s.first_timestamp_ms = frames.front().timestamp_ms;
    s.last_timestamp_ms = frames.back().timestamp_ms;
  }
  return s;
}

// Decodes every image in parallel; problems are kept in frame order.
void decode_all(const std::vector<std::filesystem::path>& files,
                const std::function<void(const std::filesystem::path&)>& read,
                std::vector<Problem>& problems) {
  std::vector<std::optional<Problem>> found(files.size());
  const auto n = static_cast<long>(files.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (long i = 0; i < n; ++i) {
    try {
      read(files[static_cast<std::size_t>(i)]);
    } catch (const DatasetError& e) {
      found[static_cast<std::size_t>(i)] = to_problem(e);
    } catch (const std::exception& e) {
      found[static_cast<std::size_t>(i)] = Problem{files[static_cast<std::size_t>(i)], e.what()};
    }
  }
  for (auto& p : found) {
    if (p) problems.push_back(std::move(*p));
  }
}

std::vector<FrameRef> scan_stream(const std::filesystem::path& dir,
                                  const std::vector<std::string>& extensions,
                                  std::vector<Problem>& problems) {
  FrameListing listing = scan_frames(dir, extensions);
  problems.insert(problems.end(), listing.problems.begin(), listing.problems.end());
  return std::move(listing.frames);
}

std::vector<std::filesystem::path> paths_of(const std::vector<FrameRef>& frames) {
  std::vector<std::filesystem::path> out;
  out.reserve(frames.size());
  for (const auto& f : frames) out.push_back(f.path);
  return out;
}

bool has_id(const std::vector<FrameRef>& frames, std::int64_t id) {
  return std::binary_search(frames.begin(), frames.end(), id, [](const auto& a, const auto& b) {
    if constexpr (std::is_same_v<std::decay_t<decltype(a)>, FrameRef>) {
      return a.id < b;
    } else {
      return a < b.id;
    }
  });
}

void check_poses(const PoseAnnotations& poses, const std::vector<FrameRef>& depth,
                 const std::filesystem::path& file, std::vector<Problem>& problems) {
  if (depth.empty()) return;
  for (const View v : kViews) {
    const auto& iv = poses.interval(v);
    for (const std::int64_t id : {iv.first, iv.last}) {
      if (!has_id(depth, id)) {
        problems.push_back({file, std::string("intervals.") + view_key(v) +
                                      " refers to depth frame " + std::to_string(id) +
                                      ", which does not exist"});
      }
    }
    if (poses.manual) {
      const std::int64_t id = (*poses.manual)[static_cast<int>(v)];
      if (!has_id(depth, id)) {
        problems.push_back({file, std::string("manual.") + view_key(v) + " refers to depth frame " +
                                      std::to_string(id) + ", which does not exist"});
      }
    }
  }
}

}  // namespace

double StreamSummary::mean_rate_hz() const {
  if (frames < 2 || last_timestamp_ms <= first_timestamp_ms) return 0.0;
  return static_cast<double>(frames - 1) / span_s();
}

std::size_t DatasetInspection::problem_count() const {
  std::size_t n = problems.size();
  for (const auto& p : patients) n += p.problems.size();
  return n;
}

PatientInspection inspect_patient(const std::filesystem::path& dataset_dir, const std::string& id,
                                  bool decode_images) {
  PatientInspection r;
  r.id = id;
  const PatientPaths paths(dataset_dir / id);
  auto& problems = r.problems;
  std::error_code ec;
  if (!std::filesystem::is_directory(paths.root, ec)) {
    problems.push_back({paths.root, "patient folder is missing"});
    return r;
  }
  collect(problems, [&] {
    r.info = read_patient_info(paths.patient_yaml);
    if (r.info->id != id) {
      throw DatasetError(paths.patient_yaml,
                         "id '" + r.info->id + "' does not match the folder name '" + id + "'");
    }
  });
  collect(problems, [&] { r.calibration = read_calibration(paths.calibration_yaml); });
  std::optional<cv::Size> depth_size, color_size;
  if (r.calibration) {
    depth_size = cv::Size(r.calibration->depth.width, r.calibration->depth.height);
    color_size = cv::Size(r.calibration->color.width, r.calibration->color.height);
  }

  const auto depth = scan_stream(paths.depth_dir, kDepthExtensions, problems);
  const auto color = scan_stream(paths.color_dir, kColorExtensions, problems);
  r.depth = summarize(depth);
  r.color = summarize(color);
  if (decode_images) {
    decode_all(
        paths_of(depth), [&](const auto& f) { read_depth_png(f, depth_size); }, problems);
    decode_all(
        paths_of(color), [&](const auto& f) { read_color_image(f, color_size); }, problems);
  }

  if (file_exists(paths.poses_yaml)) {
    r.has_poses = true;
    collect(problems, [&] {
      const PoseAnnotations poses = read_pose_annotations(paths.poses_yaml);
      r.has_manual_picks = poses.manual.has_value();
      check_poses(poses, depth, paths.poses_yaml, problems);
    });
  }
  for (const char* name : kMaskNames) {
    if (!file_exists(paths.mask(name))) continue;
    r.masks.emplace_back(name);
    collect(problems, [&] { read_mask_png(paths.mask(name), depth_size); });
  }
  if (file_exists(paths.reference_ply)) {
    r.has_reference = true;
    collect(problems, [&] {
      const Mesh m = read_ply(paths.reference_ply);
      r.reference_points = m.vertices.size();
      r.reference_triangles = m.faces.size();
    });
  }
  if (file_exists(paths.T_frontal_reference_txt)) {
    r.has_T_frontal_reference = true;
    collect(problems, [&] { read_transform_txt(paths.T_frontal_reference_txt); });
  }
  if (file_exists(paths.landmarks_yaml))
    collect(problems, [&] { read_landmarks(paths.landmarks_yaml); });
  if (file_exists(paths.frames_csv)) {
    r.has_frames_csv = true;
    collect(problems, [&] {
      for (const auto& row : read_frame_truth(paths.frames_csv)) {
        if (!depth.empty() && !has_id(depth, row.frame_id)) {
          throw DatasetError(
              paths.frames_csv,
              "row for depth frame " + std::to_string(row.frame_id) + ", which does not exist");
        }
      }
    });
  }
  if (std::filesystem::is_directory(paths.labels_dir, ec)) {
    std::vector<std::filesystem::path> labels;
    for (const auto& e : std::filesystem::directory_iterator(paths.labels_dir, ec)) {
      if (e.path().extension() == ".png") labels.push_back(e.path());
    }
    std::sort(labels.begin(), labels.end());
    r.label_images = labels.size();
    if (decode_images) {
      decode_all(
          labels, [&](const auto& f) { read_label_png(f, depth_size); }, problems);
    }
  }
  return r;
}

DatasetInspection inspect_dataset(const std::filesystem::path& dataset_dir,
                                  const InspectOptions& options) {
  DatasetInspection out;
  if (!collect(out.problems, [&] { out.info = read_dataset_info(dataset_dir); })) return out;
  std::vector<std::string> ids = out.info->patients;
  if (options.patient) {
    if (std::find(ids.begin(), ids.end(), *options.patient) == ids.end()) {
      out.problems.push_back({dataset_dir / "dataset.yaml",
                              "patient '" + *options.patient + "' is not listed in 'patients'"});
      return out;
    }
    ids = {*options.patient};
  }
  for (const auto& id : ids) {
    out.patients.push_back(inspect_patient(dataset_dir, id, options.decode_images));
  }
  return out;
}

}  // namespace tb::io
