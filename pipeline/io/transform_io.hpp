#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

namespace tb::io {

// Tolerance on R^T R = I (max abs entry), on det R = 1 and on the last row for a transform to
// count as rigid. An entry off by e moves R^T R by at most about 6e: a rotation stored in float32
// (e <= 6e-8) or printed to 6 digits (e <= 5e-7) stays below 3.1e-6; a pose tracked in float32
// drifts further as its steps compose (hundreds of steps: a few 1e-6, past the old 1e-6 bound).
// 1e-4 keeps a wide margin over those and still refuses a 0.01 % scale or shear.
inline constexpr double kRigidTolerance = 1e-4;

// Throws DatasetError (naming `file` and `what`) unless T is finite, its last row is 0 0 0 1
// and its rotation block is orthonormal with determinant +1 within kRigidTolerance.
void check_rigid(const Eigen::Matrix4d& T, const std::filesystem::path& file,
                 const std::string& what);

// A 4x4 matrix as four lines of four whitespace-separated numbers (millimetres).
Eigen::Matrix4d read_transform_txt(const std::filesystem::path& file);
void write_transform_txt(const std::filesystem::path& file, const Eigen::Matrix4d& T);

}  // namespace tb::io
