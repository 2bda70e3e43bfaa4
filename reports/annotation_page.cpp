#include "reports/annotation_page.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "pipeline/io/errors.hpp"
#include "pipeline/model/segmentation_eval.hpp"

namespace tb::reports {
namespace fs = std::filesystem;

extern const char* const kAnnotationPageTemplate;  // annotation_page_template.cpp

namespace {

constexpr int kThumbWidth = 160;
// Frames this close (in sequence positions) to a pick, the page's or the automatic one, carry
// their depth map at full resolution; the others at half, which the page scales up. A pick moved
// further is still paintable, over a coarser background.
constexpr std::ptrdiff_t kFullResolutionWindow = 30;

std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* const table =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = (bytes[i] << 16) | (two ? bytes[i + 1] << 8 : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += two ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string data_uri(const cv::Mat& image, const char* ext, const char* mime,
                     const std::vector<int>& params = {}) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(ext, image, bytes, params))
    throw std::runtime_error(std::string("annotation page: cannot encode a ") + ext + " image");
  return std::string("data:") + mime + ";base64," + base64(bytes);
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
    } else if (c == '<') {
      out += "\\u003c";  // never closes the <script> that holds the data
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string("null");
}

std::string json_numbers(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out += ',';
    out += json_number(values[i]);
  }
  return out + "]";
}

// The depth map as an annotator reads it: near is bright, and a slope shading brings out the
// body's shape; no data is black.
cv::Mat shade_depth(const cv::Mat& depth_mm) {
  std::vector<std::uint16_t> valid;
  valid.reserve(depth_mm.total());
  for (int r = 0; r < depth_mm.rows; ++r) {
    const auto* p = depth_mm.ptr<std::uint16_t>(r);
    for (int c = 0; c < depth_mm.cols; ++c)
      if (p[c]) valid.push_back(p[c]);
  }
  cv::Mat out(depth_mm.size(), CV_8UC1, cv::Scalar(0));
  if (valid.empty()) return out;
  const auto at = [&](double q) {
    auto it =
        valid.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(valid.size() - 1));
    std::nth_element(valid.begin(), it, valid.end());
    return static_cast<double>(*it);
  };
  // The body spans well under a metre of depth; what lies beyond (walls, furniture) is drawn
  // flat and dark, so that it neither distracts nor bloats the JPEG with its noise.
  const double near = at(0.02), far = std::clamp(at(0.98), near + 1.0, near + 900.0);
  cv::Mat z;
  depth_mm.convertTo(z, CV_32F);
  // The sensor's depth noise would speckle the shading (and bloat the JPEG): shade a smoothed map.
  cv::GaussianBlur(z, z, cv::Size(0, 0), 2.0);
  cv::Mat gx, gy;
  cv::Sobel(z, gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(z, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  for (int r = 0; r < depth_mm.rows; ++r) {
    const auto* d = depth_mm.ptr<std::uint16_t>(r);
    const auto* px = gx.ptr<float>(r);
    const auto* py = gy.ptr<float>(r);
    auto* o = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < depth_mm.cols; ++c) {
      if (!d[c]) continue;
      if (d[c] > far) {
        o[c] = 22;
        continue;
      }
      const double t = std::clamp((far - d[c]) / (far - near), 0.0, 1.0);
      // Slopes of a few mm a pixel are the body's curvature; edges against no data are clipped.
      const double g2 = std::min(double(px[c]) * px[c] + double(py[c]) * py[c], 400.0);
      const double lambert = 1.0 / std::sqrt(1.0 + g2 / 9.0);
      o[c] = static_cast<std::uint8_t>(std::lround(35.0 + 220.0 * (0.35 + 0.65 * t) * lambert));
    }
  }
  return out;
}

}  // namespace

std::uintmax_t write_annotation_page(const fs::path& file, const io::Patient& patient,
                                     const pose::PatientPoses& poses,
                                     const AnnotationPageState& state) {
  const auto& pairs = poses.pairing.pairs;
  const auto& depth_frames = patient.depth_frames();
  std::vector<std::int64_t> ids(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) ids[i] = depth_frames[pairs[i].depth_index].id;
  for (std::size_t v = 0; v < 3; ++v) {
    if (std::find(ids.begin(), ids.end(), state.picks[v]) == ids.end()) {
      throw io::DatasetError(patient.paths().depth_dir,
                             fmt::format("the {} pick, depth frame {}, has no colour frame paired "
                                         "with it: the annotation page shows paired frames only",
                                         io::view_key(io::kViews[v]), state.picks[v]));
    }
  }
  std::vector<bool> full(pairs.size(), false);
  std::vector<std::int64_t> near_ids(state.picks.begin(), state.picks.end());
  if (poses.selection.ok())
    near_ids.insert(near_ids.end(), poses.frame_ids.begin(), poses.frame_ids.end());
  for (const std::int64_t id : near_ids) {
    const auto at = std::find(ids.begin(), ids.end(), id);
    if (at == ids.end()) continue;
    const std::ptrdiff_t i = at - ids.begin();
    for (std::ptrdiff_t k = std::max<std::ptrdiff_t>(0, i - kFullResolutionWindow);
         k <= std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(ids.size()) - 1,
                                       i + kFullResolutionWindow);
         ++k)
      full[static_cast<std::size_t>(k)] = true;
  }
  // Every frame decoded and encoded once; the order of the output does not depend on threads.
  std::vector<std::string> thumbs(pairs.size()), depths(pairs.size());
  std::string error;
#pragma omp parallel for schedule(dynamic, 4)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(pairs.size()); ++i) {
    try {
      const auto k = static_cast<std::size_t>(i);
      const cv::Mat color = patient.read_color(pairs[k].color_index);
      cv::Mat thumb;
      const int h = std::max(1, color.rows * kThumbWidth / std::max(1, color.cols));
      cv::resize(color, thumb, cv::Size(kThumbWidth, h), 0, 0, cv::INTER_AREA);
      thumbs[k] = data_uri(thumb, ".jpg", "image/jpeg", {cv::IMWRITE_JPEG_QUALITY, 80});
      cv::Mat shaded = shade_depth(patient.read_depth(pairs[k].depth_index));
      if (!full[k]) cv::resize(shaded, shaded, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
      depths[k] = data_uri(shaded, ".jpg", "image/jpeg", {cv::IMWRITE_JPEG_QUALITY, 75});
    } catch (const std::exception& e) {
#pragma omp critical(annotation_page_error)
      if (error.empty()) error = e.what();
    }
  }
  if (!error.empty()) throw std::runtime_error(error);

  const pose::PoseSelection& sel = poses.selection;
  std::ostringstream data;
  data << "{\"patient\":" << json_string(patient.id())
       << ",\"picks_from\":" << json_string(state.picks_from)
       << ",\"width\":" << patient.depth_size().width
       << ",\"height\":" << patient.depth_size().height << ",\"frames\":[";
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const io::FrameRef& f = depth_frames[pairs[i].depth_index];
    data << (i ? "," : "") << "{\"id\":" << f.id << ",\"t\":" << f.timestamp_ms
         << ",\"thumb\":" << json_string(thumbs[i]) << ",\"depth\":" << json_string(depths[i])
         << "}";
  }
  data << "],\"curve\":{\"raw\":" << json_numbers(sel.area)
       << ",\"smoothed\":" << json_numbers(sel.smoothed)
       << ",\"level\":" << (sel.smoothed.empty() ? "null" : json_number(sel.level))
       << ",\"what\":" << json_string(to_string(sel.criterion)) << "}";
  data << ",\"automatic\":";
  if (sel.ok()) {
    data << "[" << poses.frame_ids[0] << "," << poses.frame_ids[1] << "," << poses.frame_ids[2]
         << "]";
  } else {
    data << "null";
  }
  data << ",\"picks\":[" << state.picks[0] << "," << state.picks[1] << "," << state.picks[2]
       << "],\"intervals\":[";
  for (std::size_t v = 0; v < 3; ++v)
    data << (v ? "," : "") << "[" << state.intervals[v].first << "," << state.intervals[v].last
         << "]";
  data << "],\"half_width\":" << state.interval_half_width << ",\"masks\":{";
  for (std::size_t k = 0; k < model::kEvaluatedSegments.size(); ++k) {
    data << (k ? "," : "") << json_string(model::kEvaluatedSegments[k]) << ":"
         << (state.masks[k].empty() ? std::string("null")
                                    : json_string(data_uri(state.masks[k], ".png", "image/png")));
  }
  data << "}}";

  std::string page = kAnnotationPageTemplate;
  const std::string marker = "@DATA@";
  const auto at = page.find(marker);
  if (at == std::string::npos) throw std::logic_error("annotation page template has no @DATA@");
  page.replace(at, marker.size(), data.str());
  std::ofstream out(file, std::ios::binary);
  out << page;
  out.close();
  if (!out) throw std::runtime_error(file.string() + ": cannot be written");
  return static_cast<std::uintmax_t>(page.size());
}

}  // namespace tb::reports
