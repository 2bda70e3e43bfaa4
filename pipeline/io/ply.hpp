#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace tb::io {

// A triangle mesh or, with no faces, a point cloud. Millimetres.
struct Mesh {
  struct ScalarField {
    std::string name;
    std::vector<float> values;  // one per vertex
  };

  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;               // triangles; empty for a cloud
  std::vector<Eigen::Vector3f> normals;             // empty or one per vertex
  std::vector<std::array<std::uint8_t, 3>> colors;  // empty or one per vertex (RGB)
  std::vector<ScalarField> scalars;                 // extra per-vertex values

  bool is_cloud() const { return faces.empty(); }
};

enum class PlyFormat { Ascii, BinaryLittleEndian };

// Reads ASCII and binary (little- and big-endian) PLY: vertex x/y/z (any numeric type), optional
// nx/ny/nz, red/green/blue, other scalar vertex properties as scalar fields; faces as
// `vertex_indices` or `vertex_index` lists (polygons are fan-triangulated); other elements skipped.
// Throws DatasetError for a missing, empty, truncated or malformed file: declared counts beyond
// the file's size, list counts negative or beyond the file, a list where a scalar is expected,
// a second vertex or face element, a value that is not of its declared type, coordinates that
// are not finite as float, colours outside [0, 255], and face indices that are not whole numbers
// within the vertex element.
Mesh read_ply(const std::filesystem::path& file);
// The same on a file already in memory; `file` is only named in errors.
Mesh parse_ply(const std::vector<unsigned char>& bytes, const std::filesystem::path& file);

void write_ply(const std::filesystem::path& file, const Mesh& mesh,
               PlyFormat format = PlyFormat::BinaryLittleEndian);

}  // namespace tb::io
