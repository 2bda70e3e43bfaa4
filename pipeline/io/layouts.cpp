#include "pipeline/io/layouts.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "pipeline/io/dataset.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/frames.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::io {
namespace fs = std::filesystem;

namespace {

struct ListedFrame {
  double t_s = 0.0;
  fs::path file;  // relative to the layout's folder
  int line = 0;
};

// `<timestamp> <file>` per line; `#` comments and blank lines skipped.
std::vector<ListedFrame> read_tum_list(const fs::path& list) {
  std::ifstream in(list);
  if (!in) throw DatasetError(list, "missing (the TUM layout lists its frames in it)");
  std::vector<ListedFrame> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream s(line);
    std::string t, f, extra;
    s >> t >> f;
    double v = 0.0;
    if (f.empty() || !parse_number(t, v) || !std::isfinite(v) || v < 0.0 || (s >> extra)) {
      throw DatasetError(list, "line " + std::to_string(n) +
                                   ": expected '<timestamp in s> <file>', got '" + line + "'");
    }
    out.push_back({v, f, n});
  }
  if (out.empty()) throw DatasetError(list, "lists no frames");
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i].t_s < out[i - 1].t_s) {
      throw DatasetError(list,
                         "line " + std::to_string(out[i].line) + ": the timestamp goes backwards");
    }
  }
  return out;
}

constexpr double kEpochThresholdS = 1e6;

std::string padded_id(std::size_t i) {
  std::ostringstream s;
  s << std::setw(5) << std::setfill('0') << i;
  return s.str();
}

void copy_tree(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
  if (ec) throw DatasetError(to, "cannot be written: " + ec.message());
}

// What an export writes beside its frames, for import to give the dataset back: the calibration
// (in millimetres), annotations/ and ground_truth/.
void write_export_extras(const PatientPaths& paths, const Calibration& calibration,
                         const fs::path& out) {
  Calibration c = calibration;
  c.depth_unit_mm = 1.0;
  write_calibration(out / "calibration.yaml", c);
  const fs::path annotations = paths.poses_yaml.parent_path();
  if (fs::is_directory(annotations)) copy_tree(annotations, out / "annotations");
  if (fs::is_directory(paths.root / "ground_truth"))
    copy_tree(paths.root / "ground_truth", out / "ground_truth");
}

}  // namespace

const char* to_string(DepthEncoding e) {
  switch (e) {
    case DepthEncoding::Counts:
      return "counts";
    case DepthEncoding::KinectDisparity:
      return "kinect-disparity";
    case DepthEncoding::FloatMetres:
      return "float-metres";
  }
  return "?";
}

std::optional<DepthEncoding> parse_depth_encoding(const std::string& text) {
  for (const DepthEncoding e :
       {DepthEncoding::Counts, DepthEncoding::KinectDisparity, DepthEncoding::FloatMetres}) {
    if (text == to_string(e)) return e;
  }
  return std::nullopt;
}

double kinect_disparity_to_mm(int d) {
  if (d <= 0 || d >= kKinectDisparityNone) return 0.0;
  const double per_m = kBurrusA * d + kBurrusB;  // 1 / z[m]
  if (per_m <= 1e3 / 65535.0) return 0.0;        // at or beyond what millimetres in 16 bits hold
  return 1e3 / per_m;
}

int kinect_mm_to_disparity(double mm) {
  if (!(mm > 0.0)) return kKinectDisparityNone;
  const long d = std::lround((1e3 / mm - kBurrusB) / kBurrusA);
  // The smallest disparity whose depth still fits is the deepest one kept.
  const long deepest = static_cast<long>(std::floor((1e3 / 65535.0 - kBurrusB) / kBurrusA));
  return static_cast<int>(std::clamp(d, 1L, deepest));
}

namespace {

// One frame of the input: its id as the dataset will write it, its time, its file.
struct SourceFrame {
  std::string id_text;
  std::int64_t ms = 0;
  fs::path file;
};

// The input's depth frame as millimetres, by its encoding.
cv::Mat read_input_depth(const fs::path& file, DepthEncoding encoding, double unit_mm) {
  if (encoding == DepthEncoding::FloatMetres) {
    const std::vector<unsigned char> bytes = read_file_bytes(file);
    cv::Mat m;
    try {
      m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
      throw DatasetError(file, std::string("cannot be decoded: ") + e.what());
    }
    if (m.empty()) throw DatasetError(file, "cannot be decoded as an image (float TIFF or PFM)");
    if (m.channels() != 1 || (m.depth() != CV_32F && m.depth() != CV_64F)) {
      throw DatasetError(file,
                         "is not a single-channel float image (depth in metres as float "
                         "was asked for: --depth-encoding float-metres)");
    }
    m.convertTo(m, CV_64F);
    cv::Mat mm(m.size(), CV_16UC1, cv::Scalar(0));
    for (int r = 0; r < m.rows; ++r) {
      const auto* in = m.ptr<double>(r);
      auto* out = mm.ptr<std::uint16_t>(r);
      for (int c = 0; c < m.cols; ++c) {
        if (!std::isfinite(in[c]) || in[c] <= 0.0) continue;  // no data
        const double v = std::round(in[c] * 1e3);
        if (v > 65535.0) {
          throw DatasetError(
              file, "a depth of " + std::to_string(in[c]) + " m (beyond 65.5 m): is it in metres?");
        }
        out[c] = static_cast<std::uint16_t>(v);
      }
    }
    return mm;
  }
  const cv::Mat counts = read_depth_png(file);
  if (encoding == DepthEncoding::KinectDisparity) {
    cv::Mat mm(counts.size(), CV_16UC1, cv::Scalar(0));
    for (int r = 0; r < counts.rows; ++r) {
      const auto* in = counts.ptr<std::uint16_t>(r);
      auto* out = mm.ptr<std::uint16_t>(r);
      for (int c = 0; c < counts.cols; ++c) {
        if (in[c] > kKinectDisparityNone) {
          throw DatasetError(file, "holds " + std::to_string(in[c]) + " at column " +
                                       std::to_string(c) + ", row " + std::to_string(r) +
                                       ": not the Kinect's 11-bit raw disparity (0..2047)");
        }
        out[c] = static_cast<std::uint16_t>(std::lround(kinect_disparity_to_mm(in[c])));
      }
    }
    return mm;
  }
  double max_count = 0.0;
  cv::minMaxLoc(counts, nullptr, &max_count);
  if (std::round(max_count * unit_mm) > 65535.0)
    throw DatasetError(file, "a depth beyond 65535 mm: is --depth-unit-mm right?");
  cv::Mat mm;
  counts.convertTo(mm, CV_16U, unit_mm);  // rounded to the millimetre
  return mm;
}

// Writes the frames, calibration, patient.yaml, extras and the dataset entry of one imported
// patient; the rest of an importer is reading its layout's lists.
ImportSummary write_imported_patient(const std::vector<SourceFrame>& depth,
                                     const std::vector<SourceFrame>& color, const fs::path& input,
                                     const fs::path& dataset_dir, const ImportOptions& o,
                                     double depth_unit_mm, const std::string& layout) {
  if (o.patient.empty() || o.patient.find_first_of("/\\") != std::string::npos)
    throw DatasetError(dataset_dir, "the patient id '" + o.patient + "' is not a folder name");
  if (!(depth_unit_mm > 0.0) || !std::isfinite(depth_unit_mm))
    throw DatasetError(input, "--depth-unit-mm must be a positive number");
  ImportSummary out;
  out.patient_dir = dataset_dir / o.patient;
  if (fs::exists(out.patient_dir))
    throw DatasetError(out.patient_dir, "already exists: import into a new patient id");
  Calibration calibration = kinect_v1_default_calibration();
  out.calibration_from = "the Kinect v1 defaults";
  if (o.calibration) {
    calibration = read_any_calibration(*o.calibration);
    out.calibration_from = o.calibration->string();
  } else if (fs::exists(input / "calibration.yaml")) {
    calibration = read_any_calibration(input / "calibration.yaml");
    out.calibration_from = (input / "calibration.yaml").string();
  }
  calibration.depth_unit_mm = 1.0;  // written in millimetres below

  // A failed import leaves no half-written patient behind (its folder did not exist before).
  struct Cleanup {
    fs::path dir;
    bool done = false;
    ~Cleanup() {
      std::error_code ec;
      if (!done) fs::remove_all(dir, ec);
    }
  } cleanup{out.patient_dir};
  const PatientPaths paths(out.patient_dir);
  for (const fs::path& d : {paths.depth_dir, paths.color_dir}) {
    std::error_code ec;
    fs::create_directories(d, ec);
    if (ec) throw DatasetError(d, "cannot be created: " + ec.message());
  }
  for (const SourceFrame& f : depth) {
    cv::Mat mm = read_input_depth(f.file, o.depth_encoding, depth_unit_mm);
    if (o.mirrored) cv::flip(mm, mm, 1);
    if (mm.cols != calibration.depth.width || mm.rows != calibration.depth.height) {
      throw DatasetError(f.file, "is " + std::to_string(mm.cols) + " x " + std::to_string(mm.rows) +
                                     " px; the calibration's depth camera is " +
                                     std::to_string(calibration.depth.width) + " x " +
                                     std::to_string(calibration.depth.height));
    }
    write_depth_png(paths.depth_dir / frame_file_name(f.id_text, f.ms, ".png"), mm);
  }
  for (const SourceFrame& f : color) {
    std::string ext = f.file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".jpeg") ext = ".jpg";
    if (ext != ".png" && ext != ".jpg") throw DatasetError(f.file, "is not a PNG or JPEG image");
    const fs::path to = paths.color_dir / frame_file_name(f.id_text, f.ms, ext);
    if (o.mirrored) {
      cv::Mat bgr = read_color_image(f.file);
      cv::flip(bgr, bgr, 1);
      write_color_image(to, bgr);
    } else {
      if (!fs::exists(f.file)) throw DatasetError(f.file, "missing");
      std::error_code ec;
      fs::copy_file(f.file, to, ec);
      if (ec) throw DatasetError(to, "cannot be written: " + ec.message());
    }
  }
  write_calibration(paths.calibration_yaml, calibration);
  PatientInfo info;
  info.id = o.patient;
  info.site = o.site;
  if (depth.size() > 1) {
    std::vector<double> dt;
    for (std::size_t i = 1; i < depth.size(); ++i)
      dt.push_back(static_cast<double>(depth[i].ms - depth[i - 1].ms) / 1e3);
    std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
    const double median = dt[dt.size() / 2];
    if (median > 0.0) info.frame_rate_hz = std::round(10.0 / median) / 10.0;
  }
  info.notes = "imported from the " + layout + " layout in " + input.string() +
               (o.depth_encoding != DepthEncoding::Counts
                    ? std::string(" (depth: ") + to_string(o.depth_encoding) + ")"
                    : std::string()) +
               (o.mirrored ? " (mirrored images flipped)" : "");
  write_patient_info(paths.patient_yaml, info);
  if (fs::is_directory(input / "annotations")) {
    copy_tree(input / "annotations", out.patient_dir / "annotations");
    out.copied_annotations = true;
  }
  if (fs::is_directory(input / "ground_truth")) {
    copy_tree(input / "ground_truth", out.patient_dir / "ground_truth");
    out.copied_ground_truth = true;
  }
  if (o.reference) {
    // A scan in its own frame: without T_frontal_reference.txt the sweep aligns it to the
    // frontal views.
    const Mesh scan = read_reference_scan(*o.reference, o.reference_options);
    std::error_code ec;
    fs::create_directories(paths.reference_ply.parent_path(), ec);
    if (ec)
      throw DatasetError(paths.reference_ply.parent_path(), "cannot be created: " + ec.message());
    write_ply(paths.reference_ply, scan);
    fs::remove(paths.T_frontal_reference_txt, ec);
  }
  DatasetInfo ds;
  if (fs::exists(dataset_dir / "dataset.yaml")) {
    ds = read_dataset_info(dataset_dir);
  } else {
    ds.name = o.dataset_name.empty() ? o.patient : o.dataset_name;
  }
  if (std::find(ds.patients.begin(), ds.patients.end(), o.patient) == ds.patients.end())
    ds.patients.push_back(o.patient);
  write_dataset_info(dataset_dir, ds);
  cleanup.done = true;
  out.depth_frames = static_cast<int>(depth.size());
  out.color_frames = static_cast<int>(color.size());
  return out;
}

// `[<prefix>(_|-)]<digits>(_|-)<digits>.<ext>`: the id and the milliseconds of a dump's file.
bool parse_dump_name(const std::string& name, const std::vector<std::string>& prefixes,
                     bool prefix_required, std::string& id, std::int64_t& ms) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  std::size_t at = 0;
  bool prefixed = false;
  for (const std::string& p : prefixes) {
    if (lower.size() > p.size() && lower.compare(0, p.size(), p) == 0 &&
        (lower[p.size()] == '_' || lower[p.size()] == '-')) {
      at = p.size() + 1;
      prefixed = true;
      break;
    }
  }
  if (prefix_required && !prefixed) return false;
  const auto digits = [&](std::size_t from) {
    std::size_t e = from;
    while (e < lower.size() && std::isdigit(static_cast<unsigned char>(lower[e]))) ++e;
    return e;
  };
  const std::size_t id_end = digits(at);
  if (id_end == at || id_end - at > 18 || id_end >= lower.size() ||
      (lower[id_end] != '_' && lower[id_end] != '-'))
    return false;
  const std::size_t ms_end = digits(id_end + 1);
  if (ms_end == id_end + 1 || ms_end - id_end - 1 > 18 || ms_end >= lower.size() ||
      lower[ms_end] != '.')
    return false;
  id = name.substr(at, id_end - at);
  ms = std::stoll(name.substr(id_end + 1, ms_end - id_end - 1));
  return true;
}

// One stream of an OpenNI-era dump: prefixed files in the folder itself, else a sub-folder.
std::vector<SourceFrame> list_dump_stream(const fs::path& input,
                                          const std::vector<std::string>& names,
                                          const std::vector<std::string>& extensions,
                                          const char* what) {
  std::vector<SourceFrame> out;
  const auto scan = [&](const fs::path& dir, bool prefix_required) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (!it->is_regular_file()) continue;
      std::string ext = it->path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return std::tolower(c); });
      if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) continue;
      SourceFrame f;
      if (parse_dump_name(it->path().filename().string(), names, prefix_required, f.id_text,
                          f.ms)) {
        f.file = it->path();
        out.push_back(f);
      }
    }
  };
  scan(input, true);
  fs::path from = input;
  for (std::size_t k = 0; out.empty() && k < names.size(); ++k) {
    if (fs::is_directory(input / names[k])) {
      from = input / names[k];
      scan(from, false);
    }
  }
  if (out.empty()) {
    throw DatasetError(input, std::string("no ") + what +
                                  " frames: the OpenNI dump layout names them " + names.front() +
                                  "_<id>_<ms>" + extensions.front() + " (or " + names.front() +
                                  "/<id>_<ms>" + extensions.front() + ")");
  }
  std::sort(out.begin(), out.end(), [](const SourceFrame& a, const SourceFrame& b) {
    return std::stoll(a.id_text) < std::stoll(b.id_text);
  });
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (std::stoll(out[i].id_text) == std::stoll(out[i - 1].id_text)) {
      throw DatasetError(out[i].file, std::string("has the same ") + what + " frame id as " +
                                          out[i - 1].file.filename().string());
    }
    if (out[i].ms < out[i - 1].ms) {
      throw DatasetError(out[i].file, "its timestamp is before the previous frame's (" +
                                          out[i - 1].file.filename().string() + ")");
    }
  }
  return out;
}

}  // namespace

ImportSummary import_tum(const fs::path& input, const fs::path& dataset_dir,
                         const ImportOptions& o) {
  const std::vector<ListedFrame> depth = read_tum_list(input / "depth.txt");
  const std::vector<ListedFrame> color = read_tum_list(input / "rgb.txt");
  // Milliseconds as they are for timestamps of a recording's own clock (below 1e6 s: a layout
  // that export_tum wrote gives its timestamps back exactly); from the whole second before the
  // first frame of either stream for epoch ones (TUM's), so that they fit and stay non-negative.
  const double first = std::min(depth.front().t_s, color.front().t_s);
  const double origin = first < kEpochThresholdS ? 0.0 : std::floor(first);
  const auto frames = [&](const std::vector<ListedFrame>& list) {
    std::vector<SourceFrame> out;
    for (std::size_t i = 0; i < list.size(); ++i) {
      out.push_back({padded_id(i),
                     static_cast<std::int64_t>(std::llround((list[i].t_s - origin) * 1e3)),
                     input / list[i].file});
    }
    return out;
  };
  return write_imported_patient(frames(depth), frames(color), input, dataset_dir, o,
                                o.depth_unit_mm.value_or(0.2), "TUM RGB-D");
}

ImportSummary import_openni(const fs::path& input, const fs::path& dataset_dir,
                            const ImportOptions& o) {
  if (!fs::is_directory(input)) throw DatasetError(input, "is not a folder");
  const std::vector<std::string> depth_ext = o.depth_encoding == DepthEncoding::FloatMetres
                                                 ? std::vector<std::string>{".tiff", ".tif", ".pfm"}
                                                 : std::vector<std::string>{".png"};
  std::vector<SourceFrame> depth = list_dump_stream(input, {"depth"}, depth_ext, "depth");
  std::vector<SourceFrame> color = list_dump_stream(input, {"rgb", "color", "colour", "image"},
                                                    {".png", ".jpg", ".jpeg"}, "colour");
  // Epoch milliseconds count from the whole second before the first frame of either stream.
  const std::int64_t first = std::min(depth.front().ms, color.front().ms);
  const std::int64_t origin =
      static_cast<double>(first) < kEpochThresholdS * 1e3 ? 0 : first / 1000 * 1000;
  for (auto* stream : {&depth, &color})
    for (SourceFrame& f : *stream) f.ms -= origin;
  return write_imported_patient(depth, color, input, dataset_dir, o, o.depth_unit_mm.value_or(1.0),
                                "OpenNI dump");
}

void export_tum(const fs::path& dataset_dir, const std::string& patient, const fs::path& out) {
  const PatientPaths paths(dataset_dir / patient);
  const std::vector<FrameRef> depth = list_frames(paths.depth_dir, {".png"});
  const std::vector<FrameRef> color = list_frames(paths.color_dir, {".png", ".jpg", ".jpeg"});
  for (const fs::path& d : {out / "depth", out / "rgb"}) {
    std::error_code ec;
    fs::create_directories(d, ec);
    if (ec) throw DatasetError(d, "cannot be created: " + ec.message());
  }
  const Calibration calibration = read_calibration(paths.calibration_yaml);
  const auto stamp = [](std::int64_t ms) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(6) << static_cast<double>(ms) / 1e3;
    return s.str();
  };
  std::ostringstream dl, cl;
  dl << "# depth maps\n# exported by torsobench from " << (dataset_dir / patient).string()
     << "\n# timestamp filename\n";
  cl << "# color images\n# exported by torsobench from " << (dataset_dir / patient).string()
     << "\n# timestamp filename\n";
  for (const FrameRef& f : depth) {
    const cv::Mat d = read_depth_png(f.path);
    const double scale = calibration.depth_unit_mm * 5.0;  // TUM: 5000 counts a metre
    double max_depth = 0.0;
    cv::minMaxLoc(d, nullptr, &max_depth);
    if (std::round(max_depth * scale) > 65535.0)
      throw DatasetError(f.path, "a depth beyond 13.1 m does not fit TUM's 5000 counts a metre");
    cv::Mat counts;
    d.convertTo(counts, CV_16U, scale);
    const std::string name = stamp(f.timestamp_ms);
    write_depth_png(out / "depth" / (name + ".png"), counts);
    dl << name << " depth/" << name << ".png\n";
  }
  for (const FrameRef& f : color) {
    const std::string name = stamp(f.timestamp_ms);
    const std::string ext = f.path.extension().string();
    std::error_code ec;
    fs::copy_file(f.path, out / "rgb" / (name + ext), fs::copy_options::overwrite_existing, ec);
    if (ec) throw DatasetError(out / "rgb" / (name + ext), "cannot be written: " + ec.message());
    cl << name << " rgb/" << name << ext << "\n";
  }
  write_text_file(out / "depth.txt", dl.str());
  write_text_file(out / "rgb.txt", cl.str());
  write_export_extras(paths, calibration, out);
}

void export_openni(const fs::path& dataset_dir, const std::string& patient, const fs::path& out,
                   DepthEncoding encoding) {
  const PatientPaths paths(dataset_dir / patient);
  const std::vector<FrameRef> depth = list_frames(paths.depth_dir, {".png"});
  const std::vector<FrameRef> color = list_frames(paths.color_dir, {".png", ".jpg", ".jpeg"});
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw DatasetError(out, "cannot be created: " + ec.message());
  const Calibration calibration = read_calibration(paths.calibration_yaml);
  for (const FrameRef& f : depth) {
    cv::Mat mm;
    read_depth_png(f.path).convertTo(mm, CV_64F, calibration.depth_unit_mm);
    const std::string stem = "depth_" + f.id_text + "_" + std::to_string(f.timestamp_ms);
    if (encoding == DepthEncoding::FloatMetres) {
      cv::Mat metres;
      mm.convertTo(metres, CV_32F, 1e-3);
      const fs::path to = out / (stem + ".tiff");
      if (!cv::imwrite(to.string(), metres)) throw DatasetError(to, "cannot be written");
      continue;
    }
    cv::Mat counts(mm.size(), CV_16UC1);
    for (int r = 0; r < mm.rows; ++r) {
      const auto* in = mm.ptr<double>(r);
      auto* o = counts.ptr<std::uint16_t>(r);
      for (int c = 0; c < mm.cols; ++c) {
        o[c] = encoding == DepthEncoding::KinectDisparity
                   ? static_cast<std::uint16_t>(kinect_mm_to_disparity(in[c]))
                   : static_cast<std::uint16_t>(std::lround(in[c]));
      }
    }
    write_depth_png(out / (stem + ".png"), counts);
  }
  for (const FrameRef& f : color) {
    const fs::path to = out / ("rgb_" + f.id_text + "_" + std::to_string(f.timestamp_ms) +
                               f.path.extension().string());
    fs::copy_file(f.path, to, fs::copy_options::overwrite_existing, ec);
    if (ec) throw DatasetError(to, "cannot be written: " + ec.message());
  }
  write_export_extras(paths, calibration, out);
}

}  // namespace tb::io
