#pragma once

// 64-bit FNV-1a: content fingerprints (repeated frames, masks) and the sweep's configuration
// hash. Not cryptographic; stable across platforms and runs.

#include <cstddef>
#include <cstdint>

namespace tb::io {

inline constexpr std::uint64_t kFnv1aOffset = 1469598103934665603ULL;

// Continues the hash `h` over `n` bytes (start with kFnv1aOffset).
inline std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h = kFnv1aOffset) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace tb::io
