#include "pipeline/io/frames.hpp"

#include <algorithm>
#include <map>

#include "pipeline/io/yaml_util.hpp"

namespace tb::io {

FrameListing scan_frames(const std::filesystem::path& dir,
                         const std::vector<std::string>& extensions) {
  FrameListing out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    out.problems.push_back({dir, "folder is missing"});
    return out;
  }
  // Sorted names make the report deterministic (which of two duplicates is named, and the order).
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    // With an error code: a symlink loop or a dangling link is a problem of that file, not an
    // exception that ends the listing.
    std::error_code entry_ec;
    const bool regular = entry.is_regular_file(entry_ec);
    if (entry_ec) {
      out.problems.push_back({entry.path(), "cannot be read: " + entry_ec.message()});
    } else if (regular) {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::map<std::int64_t, std::filesystem::path> seen;
  for (const std::filesystem::path& p : files) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) continue;
    const std::string stem = p.stem().string();
    const auto us = stem.find('_');
    FrameRef f;
    if (us == std::string::npos || !parse_frame_id(stem.substr(0, us), f.id) ||
        !parse_frame_id(stem.substr(us + 1), f.timestamp_ms)) {
      out.problems.push_back(
          {p,
           "frame name must be <id>_<timestamp_ms>, each digits only and at most 18 digits "
           "(non-numeric or too long frame id or timestamp)"});
      continue;
    }
    f.id_text = stem.substr(0, us);
    f.path = p;
    const auto [it, inserted] = seen.emplace(f.id, p);
    if (!inserted) {
      out.problems.push_back({p, "duplicate frame id " + std::to_string(f.id) + " (also " +
                                     it->second.filename().string() + ")"});
      continue;
    }
    out.frames.push_back(std::move(f));
  }
  if (ec) out.problems.push_back({dir, "folder cannot be listed: " + ec.message()});
  std::sort(out.frames.begin(), out.frames.end(),
            [](const FrameRef& a, const FrameRef& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < out.frames.size(); ++i) {
    if (out.frames[i].timestamp_ms < out.frames[i - 1].timestamp_ms) {
      out.problems.push_back(
          {out.frames[i].path,
           "timestamp goes backwards: " + std::to_string(out.frames[i].timestamp_ms) +
               " ms after " + std::to_string(out.frames[i - 1].timestamp_ms) + " ms of frame " +
               out.frames[i - 1].id_text});
    }
  }
  if (out.frames.empty() && out.problems.empty()) {
    out.problems.push_back({dir, "folder holds no frames"});
  }
  return out;
}

std::vector<FrameRef> list_frames(const std::filesystem::path& dir,
                                  const std::vector<std::string>& extensions) {
  FrameListing listing = scan_frames(dir, extensions);
  if (!listing.problems.empty()) {
    throw DatasetError(listing.problems.front().file, listing.problems.front().message);
  }
  return std::move(listing.frames);
}

std::string frame_file_name(const std::string& id_text, std::int64_t timestamp_ms,
                            const std::string& ext) {
  return id_text + "_" + std::to_string(timestamp_ms) + ext;
}

}  // namespace tb::io
