#include "reports/plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace tb::reports {

void write_line_plot_png(const std::filesystem::path& file, const LinePlot& p) {
  cv::Mat img(p.height, p.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 40, bottom = 50;
  const int w = p.width - left - right, h = p.height - top - bottom;
  double y_lo = INFINITY, y_hi = -INFINITY;
  std::size_t n = 0;
  for (const auto& s : p.series) {
    n = std::max(n, s.y.size());
    for (const double v : s.y) {
      if (!std::isfinite(v)) continue;
      y_lo = std::min(y_lo, v);
      y_hi = std::max(y_hi, v);
    }
  }
  if (!std::isfinite(y_lo)) y_lo = 0.0, y_hi = 1.0;
  if (y_hi <= y_lo) y_hi = y_lo + 1.0;
  const double pad = 0.05 * (y_hi - y_lo);
  y_lo -= pad;
  y_hi += pad;
  const double x_hi = std::max<double>(1.0, static_cast<double>(n) - 1.0);
  auto X = [&](double x) { return left + static_cast<int>(std::lround(x / x_hi * w)); };
  auto Y = [&](double y) {
    return top + h - static_cast<int>(std::lround((y - y_lo) / (y_hi - y_lo) * h));
  };
  const cv::Scalar grey(180, 180, 180), black(0, 0, 0);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (int t = 0; t <= 4; ++t) {
    const double y = y_lo + (y_hi - y_lo) * t / 4.0;
    cv::line(img, {left, Y(y)}, {left + w, Y(y)}, grey, 1);
    cv::putText(img, fmt::format("{:.0f}", y), {4, Y(y) + 4}, font, 0.4, black, 1, cv::LINE_AA);
  }
  for (int t = 0; t <= 5; ++t) {
    const double x = x_hi * t / 5.0;
    cv::putText(img, fmt::format("{:.0f}", x), {X(x) - 10, top + h + 18}, font, 0.4, black, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, {left, top}, {left + w, top + h}, black, 1);
  for (const auto& m : p.markers) {
    const cv::Scalar c(m.bgr[0], m.bgr[1], m.bgr[2]);
    cv::line(img, {X(m.x), top}, {X(m.x), top + h}, c, 2);
    cv::putText(img, m.label, {X(m.x) + 3, top + 14}, font, 0.4, c, 1, cv::LINE_AA);
  }
  int legend_y = top + 16;
  for (const auto& s : p.series) {
    const cv::Scalar c(s.bgr[0], s.bgr[1], s.bgr[2]);
    for (std::size_t i = 1; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i - 1]) || !std::isfinite(s.y[i])) continue;
      cv::line(img, {X(static_cast<double>(i - 1)), Y(s.y[i - 1])},
               {X(static_cast<double>(i)), Y(s.y[i])}, c, s.thickness, cv::LINE_AA);
    }
    cv::line(img, {left + w - 150, legend_y - 4}, {left + w - 125, legend_y - 4}, c, 2);
    cv::putText(img, s.label, {left + w - 120, legend_y}, font, 0.4, black, 1, cv::LINE_AA);
    legend_y += 16;
  }
  cv::putText(img, p.title, {left, 25}, font, 0.55, black, 1, cv::LINE_AA);
  cv::putText(img, p.x_label, {left + w / 2 - 40, p.height - 12}, font, 0.45, black, 1,
              cv::LINE_AA);
  cv::putText(img, p.y_label, {4, 25}, font, 0.4, black, 1, cv::LINE_AA);
  if (!cv::imwrite(file.string(), img))
    throw std::runtime_error(file.string() + ": cannot write the PNG plot");
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (const char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

}  // namespace tb::reports
