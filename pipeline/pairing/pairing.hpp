#pragma once

// Depth-color frame pairing (thesis §4.2): each depth frame is paired with the color frame of
// nearest timestamp; pairs more than 70 ms apart are rejected (the camera runs at 15 Hz, 66.7 ms
// between frames); repeated images (identical content) on either stream are dropped first, and
// a color frame is used by one pair only (the depth frame nearest to it in time keeps it).

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/io/frames.hpp"

namespace tb::pairing {

struct PairingParams {
  double max_gap_ms = 70.0;  // thesis §4.2
  bool drop_repeats = true;  // drop images identical to the previous one of their stream

  void validate() const;  // throws std::invalid_argument naming the parameter
};

struct FramePair {
  std::size_t depth_index = 0;  // into the depth stream
  std::size_t color_index = 0;  // into the color stream
  double gap_ms = 0.0;          // |t_depth - t_color|
};

struct PairingReport {
  int depth_frames = 0;
  int color_frames = 0;
  int depth_repeats_dropped = 0;
  int color_repeats_dropped = 0;
  int paired = 0;
  int rejected = 0;  // depth frames (not repeats) without a color frame within max_gap_ms

  std::string to_string() const;
};

struct Pairing {
  std::vector<FramePair> pairs;  // in depth order
  PairingReport report;
};

// Content fingerprint of each file (64-bit FNV-1a of the bytes): the same image written by the
// same encoder gives the same bytes, so equal fingerprints of neighbours mark a repeat. Files
// are read in parallel. Throws io::DatasetError when a file cannot be read.
std::vector<std::uint64_t> file_fingerprints(const std::vector<io::FrameRef>& frames);

// The same fingerprint of bytes already read.
std::uint64_t fingerprint(const std::vector<unsigned char>& bytes);

// repeat[i] is true when frame i has the same fingerprint as frame i-1 (a frame delivered again).
std::vector<bool> repeats_of(const std::vector<std::uint64_t>& fingerprints);

// The pairing on timestamps alone; `*_repeat` may be empty (nothing dropped).
Pairing pair_by_timestamp(const std::vector<std::int64_t>& depth_ms,
                          const std::vector<bool>& depth_repeat,
                          const std::vector<std::int64_t>& color_ms,
                          const std::vector<bool>& color_repeat, const PairingParams& params);

}  // namespace tb::pairing
