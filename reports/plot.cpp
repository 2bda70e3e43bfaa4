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

namespace {

// The bar chart's geometry, shared by the PNG and SVG renderers so that they draw the same thing.
struct BarLayout {
  int left = 80, right = 130, top = 45, bottom = 45;
  int w = 0, h = 0;
  double y_hi = 1.0;
  explicit BarLayout(const BarChart& c) : w(c.width - left - right), h(c.height - top - bottom) {
    double hi = 0.0;
    for (const auto& s : c.values)
      for (const double v : s)
        if (std::isfinite(v)) hi = std::max(hi, v);
    // A "nice" top: 1, 2 or 5 times a power of ten above the largest bar.
    const double mag = hi > 0 ? std::pow(10.0, std::floor(std::log10(hi))) : 1.0;
    y_hi = mag;
    for (const double f : {1.0, 2.0, 5.0, 10.0}) {
      if (f * mag >= hi) {
        y_hi = f * mag;
        break;
      }
    }
  }
  double Y(double v) const { return top + h - v / y_hi * h; }
  double group_x(std::size_t g, std::size_t n) const { return left + (g + 0.5) * w / n; }
};

const unsigned char kPalette[][3] = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},  {40, 39, 214},
                                     {189, 103, 148}, {75, 86, 140},  {194, 119, 227}};

}  // namespace

void write_bar_chart(const std::filesystem::path& stem, const BarChart& c) {
  const BarLayout L(c);
  const std::size_t ng = std::max<std::size_t>(1, c.groups.size());
  const std::size_t ns = std::max<std::size_t>(1, c.series.size());
  const double group_w = static_cast<double>(L.w) / ng, bar_w = 0.8 * group_w / ns;
  auto bar_x = [&](std::size_t g, std::size_t s) {
    return L.group_x(g, ng) - 0.4 * group_w + s * bar_w;
  };
  // PNG
  cv::Mat img(c.height, c.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n",
      c.width, c.height);
  for (int t = 0; t <= 5; ++t) {
    const double v = L.y_hi * t / 5.0;
    const int y = static_cast<int>(std::lround(L.Y(v)));
    cv::line(img, {L.left, y}, {L.left + L.w, y}, grey, 1);
    const std::string label = fmt::format("{:g}", v);
    cv::putText(img, label, {6, y + 4}, font, 0.4, black, 1, cv::LINE_AA);
    svg += fmt::format(
        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#ccc\"/>"
        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n",
        L.left, y, L.left + L.w, y, L.left - 6, y + 4, label);
  }
  for (std::size_t s = 0; s < c.values.size() && s < ns; ++s) {
    const unsigned char* col = kPalette[s % (sizeof kPalette / sizeof kPalette[0])];
    for (std::size_t g = 0; g < c.values[s].size() && g < ng; ++g) {
      const double v = c.values[s][g];
      if (!std::isfinite(v)) continue;
      const double x0 = bar_x(g, s), y0 = L.Y(std::min(v, L.y_hi));
      cv::rectangle(img, cv::Point(static_cast<int>(x0), static_cast<int>(y0)),
                    cv::Point(static_cast<int>(x0 + bar_w) - 1, L.top + L.h),
                    cv::Scalar(col[0], col[1], col[2]), cv::FILLED);
      svg += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" "
          "fill=\"#{:02x}{:02x}{:02x}\"><title>{} {}: {:g}</title></rect>\n",
          x0, y0, bar_w - 1, L.top + L.h - y0, col[2], col[1], col[0],
          xml_escape(s < c.series.size() ? c.series[s] : ""), xml_escape(c.groups[g]), v);
    }
  }
  for (std::size_t g = 0; g < c.groups.size(); ++g) {
    const int x = static_cast<int>(L.group_x(g, ng));
    cv::putText(img, c.groups[g], {x - 10, L.top + L.h + 20}, font, 0.5, black, 1, cv::LINE_AA);
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", x,
                       L.top + L.h + 20, xml_escape(c.groups[g]));
  }
  for (std::size_t s = 0; s < c.series.size(); ++s) {
    const unsigned char* col = kPalette[s % (sizeof kPalette / sizeof kPalette[0])];
    const int x = L.left + L.w + 15, y = L.top + 10 + 20 * static_cast<int>(s);
    cv::rectangle(img, {x, y - 10}, {x + 14, y + 2}, cv::Scalar(col[0], col[1], col[2]),
                  cv::FILLED);
    cv::putText(img, c.series[s], {x + 20, y}, font, 0.45, black, 1, cv::LINE_AA);
    svg += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"12\" fill=\"#{:02x}{:02x}{:02x}\"/>"
        "<text x=\"{}\" y=\"{}\">{}</text>\n",
        x, y - 10, col[2], col[1], col[0], x + 20, y, xml_escape(c.series[s]));
  }
  cv::rectangle(img, {L.left, L.top}, {L.left + L.w, L.top + L.h}, black, 1);
  cv::putText(img, c.title, {L.left, 25}, font, 0.55, black, 1, cv::LINE_AA);
  cv::putText(img, c.y_label, {6, L.top - 8}, font, 0.4, black, 1, cv::LINE_AA);
  svg += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n"
      "<text x=\"{}\" y=\"25\" font-size=\"15\">{}</text>\n<text x=\"6\" y=\"{}\">{}</text>\n"
      "</svg>\n",
      L.left, L.top, L.w, L.h, L.left, xml_escape(c.title), L.top - 8, xml_escape(c.y_label));
  const std::string png = stem.string() + ".png";
  if (!cv::imwrite(png, img)) throw std::runtime_error(png + ": cannot write the PNG figure");
  const std::string svg_file = stem.string() + ".svg";
  std::ofstream out(svg_file, std::ios::binary | std::ios::trunc);
  out << svg;
  if (!out) throw std::runtime_error(svg_file + ": cannot write the SVG figure");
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
