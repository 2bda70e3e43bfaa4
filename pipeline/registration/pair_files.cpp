#include "pipeline/registration/pair_files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::reg {
namespace {

namespace fs = std::filesystem;

cloud::DepthGrid read_grid(const YAML::Node& n, const fs::path& file) {
  cloud::DepthGrid g;
  g.width = io::as_int(io::require_key(n, "width", file), "width", file);
  g.height = io::as_int(io::require_key(n, "height", file), "height", file);
  g.fx = io::as_finite_double(io::require_key(n, "fx", file), "fx", file);
  g.fy = io::as_finite_double(io::require_key(n, "fy", file), "fy", file);
  g.cx = io::as_finite_double(io::require_key(n, "cx", file), "cx", file);
  g.cy = io::as_finite_double(io::require_key(n, "cy", file), "cy", file);
  return g;
}

cloud::ViewCloud read_cloud(const fs::path& file, const YAML::Node& pair, const std::string& key,
                            const fs::path& yaml) {
  io::Mesh m = io::read_ply(file);
  cloud::ViewCloud c;
  c.points = std::move(m.vertices);
  for (const auto& f : m.scalars) {
    if (f.name != "pixel" || !pair[key]) continue;
    c.grid = read_grid(pair[key], yaml);
    for (const float v : f.values) c.pixels.push_back(static_cast<std::int32_t>(v));
  }
  return c;
}

}  // namespace

void write_pair_cloud(const fs::path& file, const cloud::ViewCloud& c) {
  io::Mesh m;
  m.vertices = c.points;
  if (c.has_grid()) {
    io::Mesh::ScalarField f{"pixel", {}};
    f.values.reserve(c.pixels.size());
    for (const std::int32_t p : c.pixels) f.values.push_back(static_cast<float>(p));
    m.scalars.push_back(std::move(f));
  }
  io::write_ply(file, m, io::PlyFormat::BinaryLittleEndian);
}

std::string pair_grid_yaml(const cloud::DepthGrid& g) {
  return fmt::format("{{width: {}, height: {}, fx: {}, fy: {}, cx: {}, cy: {}}}", g.width, g.height,
                     io::shortest(g.fx), io::shortest(g.fy), io::shortest(g.cx),
                     io::shortest(g.cy));
}

std::vector<RegistrationPair> read_pairs(const fs::path& dir, const std::string& option) {
  if (!fs::is_directory(dir))
    throw std::invalid_argument(option + " " + dir.string() + ": not a folder");
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory() && fs::exists(e.path() / "pair.yaml")) dirs.push_back(e.path());
  }
  std::sort(dirs.begin(), dirs.end());
  if (dirs.empty())
    throw std::invalid_argument(option + " " + dir.string() +
                                ": no pair folders (made by `torsobench export-pairs`)");
  std::vector<RegistrationPair> pairs;
  for (const auto& d : dirs) {
    const fs::path yaml = d / "pair.yaml";
    const YAML::Node y = io::load_yaml_file(yaml);
    RegistrationPair p;
    p.name = d.filename().string();
    p.source = read_cloud(d / "source.ply", y, "source_grid", yaml);
    p.target = read_cloud(d / "target.ply", y, "target_grid", yaml);
    p.T_init = io::read_transform_txt(d / "T_init.txt");
    if (fs::exists(d / "T_true.txt")) p.T_true = io::read_transform_txt(d / "T_true.txt");
    pairs.push_back(std::move(p));
  }
  return pairs;
}

}  // namespace tb::reg
