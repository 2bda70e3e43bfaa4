// Writes a copy of a PLY with Gaussian noise on every vertex (for cross-checks of the distances):
//   make_noisy_copy IN.ply OUT.ply SIGMA_MM [SEED] [--ascii] [--cloud]
// --cloud drops the faces; --ascii writes ASCII PLY.
#include <iostream>
#include <random>
#include <string>

#include "pipeline/io/ply.hpp"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: make_noisy_copy IN.ply OUT.ply SIGMA_MM [SEED] [--ascii] [--cloud]\n";
    return 2;
  }
  try {
    tb::io::Mesh m = tb::io::read_ply(argv[1]);
    const double sigma = std::stod(argv[3]);
    unsigned seed = 1;
    bool ascii = false;
    for (int i = 4; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--ascii")
        ascii = true;
      else if (a == "--cloud")
        m.faces.clear();
      else
        seed = static_cast<unsigned>(std::stoul(a));
    }
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, static_cast<float>(sigma));
    for (auto& v : m.vertices) v += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
    m.normals.clear();
    tb::io::write_ply(argv[2], m,
                      ascii ? tb::io::PlyFormat::Ascii : tb::io::PlyFormat::BinaryLittleEndian);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
