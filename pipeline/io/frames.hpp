#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/io/errors.hpp"

namespace tb::io {

// One frame file `<id>_<timestamp_ms>.<ext>` of a depth or color stream.
struct FrameRef {
  std::int64_t id = 0;  // the id compared as an integer
  std::string id_text;  // the id as written (leading zeros kept)
  std::int64_t timestamp_ms = 0;
  std::filesystem::path path;
};

struct FrameListing {
  std::vector<FrameRef> frames;   // sorted by id; bad names left out
  std::vector<Problem> problems;  // every naming/order problem found
};

// Lists a frame folder. Checks: the folder exists; names are `<digits>_<digits>.<ext>` with an
// allowed extension; ids are unique (as integers); timestamps do not go backwards along the ids.
// `extensions` are lower-case with the dot (".png").
FrameListing scan_frames(const std::filesystem::path& dir,
                         const std::vector<std::string>& extensions);

// As scan_frames, but throws the first problem as a DatasetError.
std::vector<FrameRef> list_frames(const std::filesystem::path& dir,
                                  const std::vector<std::string>& extensions);

// The file name `<id>_<timestamp_ms><ext>`.
std::string frame_file_name(const std::string& id_text, std::int64_t timestamp_ms,
                            const std::string& ext);

}  // namespace tb::io
