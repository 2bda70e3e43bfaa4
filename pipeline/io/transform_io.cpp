#include "pipeline/io/transform_io.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::io {

void check_rigid(const Eigen::Matrix4d& T, const std::filesystem::path& file,
                 const std::string& what) {
  if (!T.allFinite()) throw DatasetError(file, what + " has a non-finite entry");
  const Eigen::RowVector4d last = T.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > kRigidTolerance) {
    throw DatasetError(file, what + " is not rigid: last row must be 0 0 0 1");
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > kRigidTolerance) {
    std::ostringstream msg;
    msg << what
        << " is not rigid: rotation is not orthonormal (max |R^T R - I| = " << std::setprecision(3)
        << orth << " > " << kRigidTolerance << ")";
    throw DatasetError(file, msg.str());
  }
  if (std::abs(R.determinant() - 1.0) > kRigidTolerance) {
    throw DatasetError(file, what + " is not rigid: rotation has determinant " +
                                 std::to_string(R.determinant()) + " (a reflection?)");
  }
}

Eigen::Matrix4d read_transform_txt(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw DatasetError(file, "file is missing");
  std::ifstream in(file);
  if (!in) throw DatasetError(file, "cannot be read");
  Eigen::Matrix4d T;
  std::string token;
  int count = 0;
  while (in >> token) {
    if (count >= 16) throw DatasetError(file, "more than 16 numbers; expected a 4x4 matrix");
    double v = 0.0;
    if (!parse_number(token, v)) {
      throw DatasetError(file, "'" + token + "' is not a number; expected a 4x4 matrix");
    }
    if (!std::isfinite(v)) throw DatasetError(file, "non-finite number '" + token + "'");
    T(count / 4, count % 4) = v;
    ++count;
  }
  if (count != 16) {
    throw DatasetError(file,
                       "has " + std::to_string(count) + " numbers; expected 16 (a 4x4 matrix)");
  }
  check_rigid(T, file, "transform");
  return T;
}

void write_transform_txt(const std::filesystem::path& file, const Eigen::Matrix4d& T) {
  std::ostringstream out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out << shortest(T(r, c)) << (c == 3 ? '\n' : ' ');
  }
  write_text_file(file, out.str());
}

}  // namespace tb::io
