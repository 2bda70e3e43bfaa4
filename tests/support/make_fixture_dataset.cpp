// Writes the small test fixture dataset: make_fixture_dataset OUT_DIR [PATIENTS] [FRAMES]
#include <iostream>
#include <string>

#include "pipeline/io/errors.hpp"
#include "tests/support/fixture_dataset.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: make_fixture_dataset OUT_DIR [PATIENTS] [FRAMES]\n";
    return 2;
  }
  tb::testing::FixtureOptions options;
  try {
    if (argc > 2) options.patients = std::stoi(argv[2]);
    if (argc > 3) options.frames = std::stoi(argv[3]);
    tb::testing::write_fixture_dataset(argv[1], options);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  std::cout << "wrote fixture dataset to " << argv[1] << "\n";
  return 0;
}
