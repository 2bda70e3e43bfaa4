#include "pipeline/io/annotations.hpp"

#include <sstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::io {

const char* view_key(View v) {
  switch (v) {
    case View::Left:
      return "left";
    case View::Frontal:
      return "frontal";
    case View::Right:
      return "right";
  }
  return "?";
}

const char* view_letter(View v) {
  switch (v) {
    case View::Left:
      return "L";
    case View::Frontal:
      return "F";
    case View::Right:
      return "R";
  }
  return "?";
}

PoseAnnotations read_pose_annotations(const std::filesystem::path& file) {
  const YAML::Node root = load_yaml_file(file);
  reject_unknown_keys(root, {"intervals", "manual"}, file);
  PoseAnnotations a;
  const YAML::Node intervals = require_key(root, "intervals", file);
  reject_unknown_keys(intervals, {"left", "frontal", "right"}, file, "intervals");
  for (const View v : kViews) {
    const std::string key = std::string("intervals.") + view_key(v);
    const YAML::Node node = require_key(intervals, view_key(v), file, "intervals");
    if (!node.IsSequence() || node.size() != 2) {
      throw DatasetError(file, "'" + key + "' must be [first_id, last_id]");
    }
    FrameInterval& iv = a.intervals[static_cast<int>(v)];
    iv.first = as_frame_id(node[0], key + "[0]", file);
    iv.last = as_frame_id(node[1], key + "[1]", file);
    if (iv.last < iv.first) throw DatasetError(file, "'" + key + "' ends before it starts");
  }
  if (root["manual"].IsDefined() && !root["manual"].IsNull()) {
    const YAML::Node manual = root["manual"];
    reject_unknown_keys(manual, {"left", "frontal", "right"}, file, "manual");
    std::array<std::int64_t, 3> picks{};
    for (const View v : kViews) {
      picks[static_cast<int>(v)] = as_frame_id(require_key(manual, view_key(v), file, "manual"),
                                               std::string("manual.") + view_key(v), file);
    }
    a.manual = picks;
  }
  return a;
}

void write_pose_annotations(const std::filesystem::path& file, const PoseAnnotations& a) {
  std::ostringstream out;
  out << "# Depth frame ids. intervals: where each pose holds; manual: an annotator's picks.\n"
      << "intervals:\n";
  for (const View v : kViews) {
    const auto& iv = a.interval(v);
    out << "  " << view_key(v) << ": [" << iv.first << ", " << iv.last << "]\n";
  }
  if (a.manual) {
    out << "manual:\n";
    for (const View v : kViews) {
      out << "  " << view_key(v) << ": " << (*a.manual)[static_cast<int>(v)] << "\n";
    }
  }
  write_text_file(file, out.str());
}

}  // namespace tb::io
