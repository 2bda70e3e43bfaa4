#include "pipeline/pairing/pairing.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/hash.hpp"

namespace tb::pairing {

void PairingParams::validate() const {
  if (!(max_gap_ms > 0.0) || !std::isfinite(max_gap_ms)) {
    throw std::invalid_argument("pairing.max_gap_ms must be a positive number of milliseconds");
  }
}

std::string PairingReport::to_string() const {
  return std::to_string(paired) + " pairs from " + std::to_string(depth_frames) + " depth / " +
         std::to_string(color_frames) + " color frames (" + std::to_string(rejected) +
         " depth frames rejected, no color within the gap; repeats dropped: " +
         std::to_string(depth_repeats_dropped) + " depth, " +
         std::to_string(color_repeats_dropped) + " color)";
}

std::uint64_t fingerprint(const std::vector<unsigned char>& bytes) {
  return io::fnv1a64(bytes.data(), bytes.size());
}

std::vector<std::uint64_t> file_fingerprints(const std::vector<io::FrameRef>& frames) {
  std::vector<std::uint64_t> out(frames.size(), 0);
  std::vector<char> failed(frames.size(), 0);
  const auto n = static_cast<long>(frames.size());
#pragma omp parallel for schedule(dynamic, 8)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    std::ifstream in(frames[k].path, std::ios::binary);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    if ((!in.good() && !in.eof()) || bytes.empty()) {
      failed[k] = 1;
      continue;
    }
    out[k] = fingerprint(bytes);
  }
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (failed[k])
      throw io::DatasetError(frames[k].path, "cannot read the file (missing, unreadable or empty)");
  }
  return out;
}

std::vector<bool> repeats_of(const std::vector<std::uint64_t>& fingerprints) {
  std::vector<bool> out(fingerprints.size(), false);
  for (std::size_t i = 1; i < fingerprints.size(); ++i)
    out[i] = fingerprints[i] == fingerprints[i - 1];
  return out;
}

Pairing pair_by_timestamp(const std::vector<std::int64_t>& depth_ms,
                          const std::vector<bool>& depth_repeat,
                          const std::vector<std::int64_t>& color_ms,
                          const std::vector<bool>& color_repeat, const PairingParams& params) {
  params.validate();
  auto repeat = [&](const std::vector<bool>& flags, std::size_t i) {
    return params.drop_repeats && i < flags.size() && flags[i];
  };
  Pairing out;
  PairingReport& r = out.report;
  r.depth_frames = static_cast<int>(depth_ms.size());
  r.color_frames = static_cast<int>(color_ms.size());
  std::vector<std::size_t> colors;  // kept color frames, in time order
  for (std::size_t c = 0; c < color_ms.size(); ++c) {
    if (repeat(color_repeat, c)) {
      ++r.color_repeats_dropped;
    } else {
      colors.push_back(c);
    }
  }
  std::sort(colors.begin(), colors.end(),
            [&](std::size_t a, std::size_t b) { return color_ms[a] < color_ms[b]; });
  // Nearest color frame of each depth frame.
  std::vector<FramePair> candidates;
  for (std::size_t d = 0; d < depth_ms.size(); ++d) {
    if (repeat(depth_repeat, d)) {
      ++r.depth_repeats_dropped;
      continue;
    }
    const auto it =
        std::lower_bound(colors.begin(), colors.end(), depth_ms[d],
                         [&](std::size_t c, std::int64_t t) { return color_ms[c] < t; });
    double best = INFINITY;
    std::size_t best_c = 0;
    for (auto j = it == colors.begin() ? it : std::prev(it); j != colors.end() && j <= it; ++j) {
      const double gap = std::abs(static_cast<double>(depth_ms[d] - color_ms[*j]));
      if (gap < best) {
        best = gap;
        best_c = *j;
      }
    }
    if (best > params.max_gap_ms) {
      ++r.rejected;
      continue;
    }
    candidates.push_back({d, best_c, best});
  }
  // A color image serves one pair: of the depth frames that chose it, the nearest keeps it
  // (candidates choosing the same color frame are neighbours, the streams being time-ordered).
  for (std::size_t a = 0; a < candidates.size();) {
    std::size_t b = a, best = a;
    while (b < candidates.size() && candidates[b].color_index == candidates[a].color_index) {
      if (candidates[b].gap_ms < candidates[best].gap_ms) best = b;
      ++b;
    }
    out.pairs.push_back(candidates[best]);
    r.rejected += static_cast<int>(b - a - 1);
    a = b;
  }
  r.paired = static_cast<int>(out.pairs.size());
  return out;
}

}  // namespace tb::pairing
