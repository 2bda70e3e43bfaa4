#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

namespace tb::io {

// Tolerance on R^T R = I (max abs entry) and on det R = 1 for a transform to count as rigid.
inline constexpr double kRigidTolerance = 1e-6;

// Throws DatasetError (naming `file` and `what`) unless T is finite, its last row is 0 0 0 1
// and its rotation block is orthonormal with determinant +1 within kRigidTolerance.
void check_rigid(const Eigen::Matrix4d& T, const std::filesystem::path& file,
                 const std::string& what);

// A 4x4 matrix as four lines of four whitespace-separated numbers (millimetres).
Eigen::Matrix4d read_transform_txt(const std::filesystem::path& file);
void write_transform_txt(const std::filesystem::path& file, const Eigen::Matrix4d& T);

}  // namespace tb::io
