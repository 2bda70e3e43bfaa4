#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace tb::io {

// The three views of the protocol, in the thesis's order of appearance in a recording.
enum class View { Left = 0, Frontal = 1, Right = 2 };
inline constexpr std::array<View, 3> kViews = {View::Left, View::Frontal, View::Right};
const char* view_key(View v);     // "left", "frontal", "right" (poses.yaml keys)
const char* view_letter(View v);  // "L", "F", "R"

// The manual segmentation masks of dataset format v1, on the manually picked frames.
inline constexpr std::array<const char*, 4> kMaskNames = {"wPC_F", "rPC_F", "rPC_L", "rPC_R"};

struct FrameInterval {
  std::int64_t first = 0;
  std::int64_t last = 0;
  bool contains(std::int64_t id) const { return id >= first && id <= last; }
};

// annotations/poses.yaml: `intervals` is required; `manual` is optional (an annotator's picks).
struct PoseAnnotations {
  std::array<FrameInterval, 3> intervals{};           // indexed by View
  std::optional<std::array<std::int64_t, 3>> manual;  // indexed by View

  const FrameInterval& interval(View v) const { return intervals[static_cast<int>(v)]; }
};

PoseAnnotations read_pose_annotations(const std::filesystem::path& file);
void write_pose_annotations(const std::filesystem::path& file, const PoseAnnotations& poses);

}  // namespace tb::io
