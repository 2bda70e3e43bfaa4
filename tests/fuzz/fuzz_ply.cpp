// The PLY reader, ASCII and both binary byte orders (the corpus holds all three).
#include <vector>

#include "pipeline/io/ply.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int TB_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::vector<unsigned char> bytes(data, data + size);
  tb::fuzz::expect_clean_refusal("fuzz.ply", [&] {
    const tb::io::Mesh m = tb::io::parse_ply(bytes, "fuzz.ply");
    // What a reader promises: finite vertices and faces within them.
    for (const auto& v : m.vertices) {
      if (!v.allFinite()) std::abort();
    }
    for (const auto& f : m.faces) {
      for (int k = 0; k < 3; ++k) {
        if (f[k] < 0 || static_cast<std::size_t>(f[k]) >= m.vertices.size()) std::abort();
      }
    }
  });
  return 0;
}
