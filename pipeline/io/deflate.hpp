#pragma once

// A fast zlib (RFC 1950/1951) encoder for images made of long runs, such as the generator's
// label images: runs of a repeated byte become (length, distance 1) matches and everything is
// Huffman coded with dynamic codes per 64 KiB block; there is no general match search. On a
// 640x480 label image under the SUB filter this takes ~0.1 ms where libdeflate's fastest level
// takes ~1 ms, for the same size within 2 %. (On noisy depth rows the search pays for itself:
// libdeflate makes them ~20 % smaller in about the same time, so depth stays with it.)

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tb::io {

// Appends the zlib stream of `data` to `out` (any size, including 0).
void zlib_compress_runs(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out);

}  // namespace tb::io
