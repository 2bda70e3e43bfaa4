#include "ground_truth/preview.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/patient.hpp"

namespace tb::gt {
namespace {

cv::Mat depth_tile(const cv::Mat& d) {
  cv::Mat scaled;
  d.convertTo(scaled, CV_8U, 255.0 / 2500.0, -500.0 * 255.0 / 2500.0);  // 500..3000 mm
  cv::Mat color;
  cv::applyColorMap(255 - scaled, color, cv::COLORMAP_JET);
  color.setTo(cv::Scalar(0, 0, 0), d == 0);
  return color;
}

cv::Mat label_tile(const cv::Mat& l) {
  static const cv::Vec3b kPalette[10] = {
      {40, 40, 40},  {80, 200, 80},   {60, 60, 230}, {230, 80, 60}, {0, 200, 230},
      {200, 0, 200}, {200, 200, 200}, {0, 140, 255}, {140, 90, 40}, {255, 255, 255}};
  cv::Mat out(l.size(), CV_8UC3);
  for (int y = 0; y < l.rows; ++y) {
    for (int x = 0; x < l.cols; ++x)
      out.at<cv::Vec3b>(y, x) = kPalette[std::min<int>(l.at<std::uint8_t>(y, x), 9)];
  }
  return out;
}

cv::Mat sheet(const std::vector<cv::Mat>& tiles, const std::vector<std::string>& captions) {
  const int cols = 4, tw = 320, th = 240;
  const int rows = static_cast<int>((tiles.size() + cols - 1) / cols);
  cv::Mat out(rows * th, cols * tw, CV_8UC3, cv::Scalar(0, 0, 0));
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    cv::Mat small;
    cv::resize(tiles[i], small, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
    cv::putText(small, captions[i], {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    small.copyTo(
        out(cv::Rect(static_cast<int>(i % cols) * tw, static_cast<int>(i / cols) * th, tw, th)));
  }
  return out;
}

}  // namespace

std::vector<std::filesystem::path> write_contact_sheets(const std::filesystem::path& patient_dir,
                                                        int tiles) {
  const auto dataset = patient_dir.parent_path();
  const io::Patient p = io::Patient::open(dataset, patient_dir.filename().string());
  const auto& depth = p.depth_frames();
  const auto& color = p.color_frames();
  std::vector<io::FrameTruth> truth;
  if (std::filesystem::exists(p.paths().frames_csv))
    truth = io::read_frame_truth(p.paths().frames_csv);
  std::vector<cv::Mat> d_tiles, c_tiles, l_tiles;
  std::vector<std::string> captions;
  const int n = std::min<int>(tiles, static_cast<int>(depth.size()));
  for (int i = 0; i < n; ++i) {
    const std::size_t k =
        n == 1 ? 0
               : static_cast<std::size_t>(i) * (depth.size() - 1) / static_cast<std::size_t>(n - 1);
    const auto& f = depth[k];
    std::string caption = "#" + f.id_text + "  " + std::to_string(f.timestamp_ms) + " ms";
    for (const auto& t : truth) {
      if (t.frame_id == f.id)
        caption += "  yaw " + std::to_string(static_cast<int>(std::lround(t.yaw_deg)));
    }
    captions.push_back(caption);
    d_tiles.push_back(depth_tile(p.read_depth(k)));
    if (!color.empty()) {
      const auto nearest =
          std::min_element(color.begin(), color.end(), [&](const auto& a, const auto& b) {
            return std::llabs(a.timestamp_ms - f.timestamp_ms) <
                   std::llabs(b.timestamp_ms - f.timestamp_ms);
          });
      c_tiles.push_back(p.read_color(static_cast<std::size_t>(nearest - color.begin())));
    }
    const auto label_file = p.paths().label(f.id_text);
    if (std::filesystem::exists(label_file))
      l_tiles.push_back(label_tile(io::read_label_png(label_file)));
  }
  const auto dir = patient_dir / "preview";
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> written;
  auto save = [&](const std::vector<cv::Mat>& t, const char* name) {
    if (t.size() != captions.size()) return;
    const auto file = dir / name;
    io::write_color_image(file, sheet(t, captions));
    written.push_back(file);
  };
  save(d_tiles, "depth.png");
  save(c_tiles, "color.png");
  save(l_tiles, "labels.png");
  return written;
}

}  // namespace tb::gt
