// Writes the seed corpora of the fuzz targets from one generated patient and the repository's
// own configuration files: fuzz_seeds PATIENT_DIR REPO_DIR OUT_DIR. Each target's folder gets
// small, valid inputs in every form its reader takes (the first byte picks the loader where a
// target serves several), so that the fuzzer starts from the real formats.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "pipeline/io/dataset.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/ply.hpp"

namespace fs = std::filesystem;

namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_seed(const fs::path& dir, const std::string& name, char selector,
                const std::string& body, bool with_selector = true) {
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  if (with_selector) out.put(selector);
  out << body;
}

fs::path first_file(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files.at(0);
}

// The first `keep` vertices of a mesh and the faces among them.
tb::io::Mesh reduced(const tb::io::Mesh& m, int keep) {
  tb::io::Mesh r;
  const auto n = static_cast<std::size_t>(std::min<int>(keep, static_cast<int>(m.vertices.size())));
  r.vertices.assign(m.vertices.begin(), m.vertices.begin() + static_cast<long>(n));
  if (m.normals.size() == m.vertices.size())
    r.normals.assign(m.normals.begin(), m.normals.begin() + static_cast<long>(n));
  if (m.colors.size() == m.vertices.size())
    r.colors.assign(m.colors.begin(), m.colors.begin() + static_cast<long>(n));
  for (const auto& f : m.faces) {
    if (f.maxCoeff() < static_cast<int>(n)) r.faces.push_back(f);
  }
  return r;
}

// Big-endian binary PLY (the writer makes ASCII and little-endian only).
std::string big_endian_ply(const tb::io::Mesh& m) {
  std::string s = "ply\nformat binary_big_endian 1.0\nelement vertex " +
                  std::to_string(m.vertices.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(m.faces.size()) + "\nproperty list uchar int vertex_indices\n" +
                  "end_header\n";
  auto put = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const char*>(p);
    for (std::size_t i = n; i-- > 0;) s.push_back(b[i]);
  };
  for (const auto& v : m.vertices) {
    for (int k = 0; k < 3; ++k) put(&v[k], 4);
  }
  for (const auto& f : m.faces) {
    s.push_back(3);
    for (int k = 0; k < 3; ++k) put(&f[k], 4);
  }
  return s;
}

std::string png_of(const fs::path& scratch, const cv::Mat& m, bool label) {
  const fs::path f = scratch / "seed.png";
  if (label) {
    tb::io::write_label_png(f, m);
  } else if (m.type() == CV_16UC1) {
    tb::io::write_depth_png(f, m);
  } else {
    tb::io::write_mask_png(f, m);
  }
  return read_all(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: fuzz_seeds PATIENT_DIR REPO_DIR OUT_DIR\n");
    return 2;
  }
  const tb::io::PatientPaths p(argv[1]);
  const fs::path repo = argv[2], out = argv[3];
  fs::create_directories(out);

  const tb::io::Mesh small = reduced(tb::io::read_ply(p.reference_ply), 40);
  for (const auto& [name, format] :
       {std::pair{"ascii.ply", tb::io::PlyFormat::Ascii},
        std::pair{"binary_le.ply", tb::io::PlyFormat::BinaryLittleEndian}}) {
    tb::io::write_ply(out / "ply" / name, small, format);
  }
  write_seed(out / "ply", "binary_be.ply", 0, big_endian_ply(small), false);

  // fuzz_yaml: 0 dataset, 1 patient, 2 calibration, 3 poses, 4 scenario, 5 baseline, 6 landmarks,
  // 7 breasts
  const fs::path yaml = out / "yaml";
  write_seed(yaml, "dataset.yaml", 0, read_all(p.root.parent_path() / "dataset.yaml"));
  write_seed(yaml, "patient.yaml", 1, read_all(p.patient_yaml));
  write_seed(yaml, "calibration.yaml", 2, read_all(p.calibration_yaml));
  if (fs::exists(p.poses_yaml)) write_seed(yaml, "poses.yaml", 3, read_all(p.poses_yaml));
  for (const char* s : {"S1", "S2", "S3", "S4"}) {
    write_seed(yaml, std::string("scenario_") + s + ".yaml", 4,
               read_all(repo / "scenarios" / (std::string(s) + ".yaml")));
  }
  write_seed(yaml, "baseline.yaml", 5, read_all(repo / "reports" / "baselines" / "ci.yaml"));
  write_seed(yaml, "landmarks.yaml", 6,
             "frame: 12\nreference:\n  notch: [0, -300, 80]\n  left: [95, -120, 140]\n"
             "  right: [-95, -120, 140]\nfrontal:\n  notch: [320, 118]\n  left: [360, 221]\n"
             "  right: [280, 221]\n");
  if (fs::exists(p.breasts_yaml)) write_seed(yaml, "breasts.yaml", 7, read_all(p.breasts_yaml));

  // fuzz_text: 0 transform, 1 frames.csv (its first rows), 2 OBJ, 3 STL, 4 calibrations
  write_seed(out / "text", "scan.obj", 2,
             "# a scan\nv 0 0 0.9\nv 0.1 0 0.9\nv 0 0.15 0.92\nv 0 0 1\nvt 0 0\n"
             "f 1/1 2/1 3/1 4/1\nf -1 -2 -3\n");
  write_seed(out / "text", "scan.stl", 3,
             "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
             "vertex 0 1 0\nendloop\nendfacet\nendsolid s\n");
  write_seed(out / "text", "ros.yaml", 4,
             "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [525, "
             "0, 319.5, 0, 525, 239.5, 0, 0, 1]}\ndistortion_coefficients: {rows: 1, cols: 5, "
             "data: [0, 0, 0, 0, 0]}\n");
  write_seed(out / "text", "calibration.yaml", 4, read_all(p.calibration_yaml));
  write_seed(out / "text", "transform.txt", 0, read_all(p.T_frontal_reference_txt));
  {
    std::ifstream in(p.frames_csv);
    std::string rows, line;
    for (int i = 0; i < 6 && std::getline(in, line); ++i) rows += line + "\n";
    write_seed(out / "text", "frames.csv", 1, rows);
  }

  // fuzz_image: 0/1 depth, 2 colour, 3 mask, 4 label; small crops beside one full frame
  const fs::path img = out / "image", scratch = out / ".scratch";
  fs::create_directories(scratch);
  const cv::Mat depth = tb::io::read_depth_png(first_file(p.depth_dir));
  const cv::Mat crop = depth(cv::Rect(200, 150, 32, 24)).clone();
  write_seed(img, "depth_small.png", 0, png_of(scratch, crop, false));
  write_seed(img, "depth_full.png", 1, read_all(first_file(p.depth_dir)));
  std::vector<unsigned char> jpg;
  cv::imencode(".jpg", tb::io::read_color_image(first_file(p.color_dir))(cv::Rect(0, 0, 16, 16)),
               jpg);
  write_seed(img, "color_small.jpg", 2, std::string(jpg.begin(), jpg.end()));
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(10, 20, 30)), png);
  write_seed(img, "color_small.png", 2, std::string(png.begin(), png.end()));
  cv::Mat mask(24, 32, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(8, 6, 16, 12)).setTo(255);
  write_seed(img, "mask.png", 3, png_of(scratch, mask, false));
  const cv::Mat labels = tb::io::read_label_png(first_file(p.labels_dir));
  write_seed(img, "label.png", 4,
             png_of(scratch, labels(cv::Rect(200, 150, 32, 24)).clone(), true));

  // fuzz_deflate: raw label rows (first byte: the width)
  const cv::Mat row_block = labels(cv::Rect(180, 200, 64, 8)).clone();
  write_seed(out / "deflate", "labels.bin", 63,
             std::string(row_block.datastart, row_block.dataend));
  fs::remove_all(scratch);
  return 0;
}
