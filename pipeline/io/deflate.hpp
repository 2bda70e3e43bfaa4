#pragma once

// A fast zlib (RFC 1950/1951) encoder for images made of long runs, such as the generator's
// label images: runs of a repeated byte become (length, distance 1) matches and everything is
// Huffman coded with dynamic codes per 64 KiB block; there is no general match search. On a
// 640x480 label image under the SUB filter this takes ~0.1 ms where libdeflate's fastest level
// takes ~1 ms; the streams are ~11 % larger (T7_001's 522 label images: 2.64 MB against 2.38 MB
// at level 1). (On noisy depth rows the search pays for itself:
// libdeflate makes them ~20 % smaller in about the same time, so depth stays with it.)

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tb::io {

// Appends the zlib stream of `data` to `out` (any size, including 0).
void zlib_compress_runs(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out);

}  // namespace tb::io
