#include "pipeline/io/frame_truth.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::io {
namespace {

std::string header() {
  std::string h = "frame_id,yaw_deg,breathing_phase";
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) h += ",T" + std::to_string(r) + std::to_string(c);
  }
  return h;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

std::vector<FrameTruth> read_frame_truth(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw DatasetError(file, "file is missing or unreadable");
  std::string line;
  if (!std::getline(in, line)) throw DatasetError(file, "file is empty");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != header()) throw DatasetError(file, "header must be: " + header());
  std::vector<FrameTruth> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto cells = split_csv(line);
    const std::string where = "line " + std::to_string(line_no);
    if (cells.size() != 19) {
      throw DatasetError(file,
                         where + ": expected 19 columns, found " + std::to_string(cells.size()));
    }
    FrameTruth t;
    if (!parse_frame_id(cells[0], t.frame_id)) {
      throw DatasetError(file, where + ": frame_id '" + cells[0] + "' is not a frame id");
    }
    std::vector<double> v(18);
    for (std::size_t i = 1; i < 19; ++i) {
      if (!parse_number(cells[i], v[i - 1])) {
        throw DatasetError(file, where + ": '" + cells[i] + "' is not a number");
      }
      if (!std::isfinite(v[i - 1])) throw DatasetError(file, where + ": non-finite number");
    }
    t.yaw_deg = v[0];
    t.breathing_phase = v[1];
    for (int k = 0; k < 16; ++k) t.T_camera_body(k / 4, k % 4) = v[static_cast<std::size_t>(2 + k)];
    check_rigid(t.T_camera_body, file, where + ": T_camera_body");
    if (!rows.empty() && t.frame_id <= rows.back().frame_id) {
      throw DatasetError(file, where + ": frame ids must increase");
    }
    rows.push_back(t);
  }
  return rows;
}

void write_frame_truth(const std::filesystem::path& file, const std::vector<FrameTruth>& rows) {
  std::ostringstream out;
  out << header() << "\n";
  for (const auto& t : rows) {
    out << t.frame_id << ',' << shortest(t.yaw_deg) << ',' << shortest(t.breathing_phase);
    for (int k = 0; k < 16; ++k) out << ',' << shortest(t.T_camera_body(k / 4, k % 4));
    out << "\n";
  }
  write_text_file(file, out.str());
}

}  // namespace tb::io
