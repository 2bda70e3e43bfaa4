#include "pipeline/io/deflate.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <queue>
#include <utility>

namespace tb::io {
namespace {

constexpr std::size_t kBlockInput = std::size_t{1} << 16;  // input bytes per block (own codes each)
constexpr int kLitLenSymbols = 286, kEndOfBlock = 256;

// Length symbols 257..285 (RFC 1951 §3.2.5): base length and extra bits.
constexpr std::array<int, 29> kLengthBase = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                             15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                             67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<int, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                              2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
// The order in which the code-length code's lengths are sent.
constexpr std::array<int, 19> kCodeLengthOrder = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                                  11, 4,  12, 3, 13, 2, 14, 1, 15};

// For each match length 3..258: the index into the tables above (258 has a code of its own).
const std::array<std::uint8_t, 259>& length_index() {
  static const std::array<std::uint8_t, 259> table = [] {
    std::array<std::uint8_t, 259> t{};
    for (int i = 0; i < 28; ++i) {
      for (int len = kLengthBase[i]; len < kLengthBase[i] + (1 << kLengthExtra[i]) && len <= 258;
           ++len) {
        t[static_cast<std::size_t>(len)] = static_cast<std::uint8_t>(i);
      }
    }
    t[258] = 28;
    return t;
  }();
  return table;
}

// Huffman code lengths for `freq`, none longer than `limit`. Huffman's construction; while the
// longest code is too long, the frequencies are halved (rounding up, so no used symbol drops
// out) and the tree built again. At least two symbols get a code, so the code is complete.
void huffman_lengths(const std::uint32_t* freq, int n, int limit, std::uint8_t* lengths) {
  std::vector<std::uint32_t> f(freq, freq + n);
  int used =
      static_cast<int>(std::count_if(f.begin(), f.end(), [](std::uint32_t x) { return x > 0; }));
  for (int i = 0; i < n && used < 2; ++i) {
    if (f[static_cast<std::size_t>(i)] == 0) {
      f[static_cast<std::size_t>(i)] = 1;
      ++used;
    }
  }
  std::vector<int> child0, child1, depth;
  for (;;) {
    // Nodes 0..n-1 are the symbols; internal nodes follow in order of creation. Ties go to the
    // lower node id, so the code is the same on every platform.
    using Item = std::pair<std::uint64_t, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (int i = 0; i < n; ++i) {
      if (f[static_cast<std::size_t>(i)] > 0) queue.emplace(f[static_cast<std::size_t>(i)], i);
    }
    child0.assign(static_cast<std::size_t>(n), -1);
    child1.assign(static_cast<std::size_t>(n), -1);
    while (queue.size() > 1) {
      const Item a = queue.top();
      queue.pop();
      const Item b = queue.top();
      queue.pop();
      child0.push_back(a.second);
      child1.push_back(b.second);
      queue.emplace(a.first + b.first, static_cast<int>(child0.size()) - 1);
    }
    depth.assign(child0.size(), 0);
    int longest = 0;
    for (int node = static_cast<int>(child0.size()) - 1; node >= n;
         --node) {  // parents before children
      for (const int c :
           {child0[static_cast<std::size_t>(node)], child1[static_cast<std::size_t>(node)]}) {
        depth[static_cast<std::size_t>(c)] = depth[static_cast<std::size_t>(node)] + 1;
        longest = std::max(longest, depth[static_cast<std::size_t>(c)]);
      }
    }
    if (longest <= limit) break;
    for (auto& x : f) x = (x + 1) / 2;
  }
  for (int i = 0; i < n; ++i) {
    lengths[i] = f[static_cast<std::size_t>(i)] > 0
                     ? static_cast<std::uint8_t>(depth[static_cast<std::size_t>(i)])
                     : 0;
  }
}

// Canonical codes (RFC 1951 §3.2.2), bit-reversed for the LSB-first bit stream.
void canonical_codes(const std::uint8_t* lengths, int n, std::uint16_t* codes) {
  int count[16] = {0};
  for (int i = 0; i < n; ++i) ++count[lengths[i]];
  count[0] = 0;
  int next[16] = {0};
  for (int bits = 1, code = 0; bits < 16; ++bits) {
    code = (code + count[bits - 1]) << 1;
    next[bits] = code;
  }
  for (int i = 0; i < n; ++i) {
    const int len = lengths[i];
    if (len == 0) continue;
    const int code = next[len]++;
    int reversed = 0;
    for (int b = 0; b < len; ++b) reversed |= ((code >> b) & 1) << (len - 1 - b);
    codes[i] = static_cast<std::uint16_t>(reversed);
  }
}

// LSB-first bits into a buffer sized beforehand (with 8 bytes to spare).
class BitWriter {
 public:
  explicit BitWriter(std::uint8_t* p) : p_(p) {}
  // n <= 32.
  void put(std::uint32_t bits, int n) {
    acc_ |= static_cast<std::uint64_t>(bits) << n_;
    n_ += n;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    // Branch-free: store all eight bytes, move on by the whole ones.
    std::memcpy(p_, &acc_, 8);
    p_ += n_ >> 3;
    acc_ >>= n_ & ~7;  // n_ <= 7 + 32 here
    n_ &= 7;
#else
    while (n_ >= 8) {
      *p_++ = static_cast<std::uint8_t>(acc_);
      acc_ >>= 8;
      n_ -= 8;
    }
#endif
  }
  std::uint8_t* finish() {  // pads the last byte with zeros
    if (n_ > 0) *p_++ = static_cast<std::uint8_t>(acc_);
    acc_ = 0;
    n_ = 0;
    return p_;
  }

 private:
  std::uint8_t* p_;
  std::uint64_t acc_ = 0;
  int n_ = 0;  // < 8 between calls
};

// Whether p[0..3] are all equal.
bool same4(const std::uint8_t* p) {
  std::uint32_t w;
  std::memcpy(&w, p, 4);
  return w == 0x01010101u * (w & 0xFFu);
}

// How many of p[0..cap) equal b, given that the first `known` do: eight bytes at a time.
std::size_t run_length(const std::uint8_t* p, std::uint8_t b, std::size_t known, std::size_t cap) {
  std::size_t r = known;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  const std::uint64_t pattern = 0x0101010101010101ull * b;
  while (r + 8 <= cap) {
    std::uint64_t w;
    std::memcpy(&w, p + r, 8);
    const std::uint64_t diff = w ^ pattern;
    if (diff != 0)
      return r + static_cast<std::size_t>(__builtin_ctzll(diff)) / 8;  // first differing byte
    r += 8;
  }
#endif
  while (r < cap && p[r] == b) ++r;
  return r;
}

}  // namespace

void zlib_compress_runs(const std::uint8_t* data, std::size_t n, std::vector<std::uint8_t>& out) {
  const auto& len_index = length_index();
  const std::size_t blocks = std::max<std::size_t>(1, (n + kBlockInput - 1) / kBlockInput);
  // Bound: a literal takes at most 15 bits; a block header well under 400 bytes.
  const std::size_t start = out.size();
  out.resize(start + 2 + n * 15 / 8 + blocks * 400 + 16);
  out[start] = 0x78;      // deflate, 32 KiB window
  out[start + 1] = 0x01;  // no dictionary, fastest; (0x78 * 256 + 0x01) % 31 == 0
  BitWriter bits(out.data() + start + 2);

  // Tokens of one block: a literal byte (0..255) or 256 + the length of a run of the byte
  // before it (a match at distance 1).
  thread_local std::vector<std::uint16_t> tokens;
  std::size_t pos = 0;
  for (std::size_t block = 0; block < blocks; ++block) {
    const std::size_t end = std::min(n, pos + kBlockInput);
    tokens.clear();
    std::array<std::uint32_t, kLitLenSymbols> freq{};
    for (std::size_t i = pos; i < end;) {
      // A run needs the byte before and at least three more equal to it: one test for all four
      // (depth rows have few runs, and a byte-by-byte test mispredicts often).
      if (i > 0 && i + 3 <= end && same4(data + i - 1)) {
        const std::uint8_t b = data[i - 1];
        const std::size_t cap = std::min<std::size_t>(258, end - i);
        const std::size_t r = run_length(data + i, b, 3, cap);
        tokens.push_back(static_cast<std::uint16_t>(256 + r));
        ++freq[static_cast<std::size_t>(257 + len_index[r])];
        i += r;
        continue;
      }
      tokens.push_back(data[i]);
      ++freq[data[i]];
      ++i;
    }
    freq[kEndOfBlock] = 1;

    std::array<std::uint8_t, kLitLenSymbols> lit_len{};
    std::array<std::uint16_t, kLitLenSymbols> lit_code{};
    huffman_lengths(freq.data(), kLitLenSymbols, 15, lit_len.data());
    canonical_codes(lit_len.data(), kLitLenSymbols, lit_code.data());
    int hlit = kLitLenSymbols;
    while (hlit > 257 && lit_len[static_cast<std::size_t>(hlit - 1)] == 0) --hlit;
    // Distance codes: only code 0 (distance 1) is used; codes 0 and 1 get one bit each, which
    // keeps the code complete for every decoder.
    constexpr int hdist = 2;

    // The code lengths, run-length coded with symbols 16 (repeat the last 3-6 times), 17 (3-10
    // zeros) and 18 (11-138 zeros).
    std::vector<std::uint8_t> all(lit_len.begin(), lit_len.begin() + hlit);
    all.push_back(1);
    all.push_back(1);
    std::vector<std::pair<std::uint8_t, std::uint8_t>> cl;  // symbol, extra value
    std::array<std::uint32_t, 19> cl_freq{};
    auto emit = [&](int sym, int extra) {
      cl.emplace_back(static_cast<std::uint8_t>(sym), static_cast<std::uint8_t>(extra));
      ++cl_freq[static_cast<std::size_t>(sym)];
    };
    for (std::size_t i = 0; i < all.size();) {
      const std::uint8_t v = all[i];
      std::size_t r = 1;
      while (i + r < all.size() && all[i + r] == v) ++r;
      i += r;
      if (v == 0) {
        while (r >= 11) {
          const std::size_t k = std::min<std::size_t>(r, 138);
          emit(18, static_cast<int>(k - 11));
          r -= k;
        }
        if (r >= 3) {
          emit(17, static_cast<int>(r - 3));
          r = 0;
        }
      } else {
        emit(v, 0);
        --r;
        while (r >= 3) {
          const std::size_t k = std::min<std::size_t>(r, 6);
          emit(16, static_cast<int>(k - 3));
          r -= k;
        }
      }
      for (; r > 0; --r) emit(v, 0);
    }
    std::array<std::uint8_t, 19> cl_len{};
    std::array<std::uint16_t, 19> cl_code{};
    huffman_lengths(cl_freq.data(), 19, 7, cl_len.data());
    canonical_codes(cl_len.data(), 19, cl_code.data());
    int hclen = 19;
    while (
        hclen > 4 &&
        cl_len[static_cast<std::size_t>(kCodeLengthOrder[static_cast<std::size_t>(hclen - 1)])] ==
            0)
      --hclen;

    bits.put(block + 1 == blocks ? 1 : 0, 1);  // BFINAL
    bits.put(2, 2);                            // dynamic Huffman codes
    bits.put(static_cast<std::uint32_t>(hlit - 257), 5);
    bits.put(hdist - 1, 5);
    bits.put(static_cast<std::uint32_t>(hclen - 4), 4);
    for (int k = 0; k < hclen; ++k)
      bits.put(cl_len[static_cast<std::size_t>(kCodeLengthOrder[static_cast<std::size_t>(k)])], 3);
    for (const auto& [sym, extra] : cl) {
      bits.put(cl_code[sym], cl_len[sym]);
      if (sym == 16)
        bits.put(extra, 2);
      else if (sym == 17)
        bits.put(extra, 3);
      else if (sym == 18)
        bits.put(extra, 7);
    }
    for (const std::uint16_t t : tokens) {
      if (t < 256) {
        bits.put(lit_code[t], lit_len[t]);
        continue;
      }
      const int len = t - 256;
      const int li = len_index[static_cast<std::size_t>(len)];
      const auto sym = static_cast<std::size_t>(257 + li);
      bits.put(lit_code[sym], lit_len[sym]);
      if (kLengthExtra[static_cast<std::size_t>(li)] > 0) {
        bits.put(static_cast<std::uint32_t>(len - kLengthBase[static_cast<std::size_t>(li)]),
                 kLengthExtra[static_cast<std::size_t>(li)]);
      }
      bits.put(0, 1);  // distance code 0: distance 1
    }
    bits.put(lit_code[kEndOfBlock], lit_len[kEndOfBlock]);
    pos = end;
  }
  std::uint8_t* p = bits.finish();
  const std::uint32_t adler = libdeflate_adler32(1, data, n);
  for (int s = 24; s >= 0; s -= 8) *p++ = static_cast<std::uint8_t>(adler >> s);
  out.resize(static_cast<std::size_t>(p - out.data()));
}

}  // namespace tb::io
