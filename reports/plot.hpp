#pragma once

// Small line plots rendered with OpenCV's drawing functions (PNG), for the per-patient figures
// (the closest-region area curve of thesis figure 4.7).

#include <filesystem>
#include <string>
#include <vector>

namespace tb::reports {

struct PlotSeries {
  std::string label;
  std::vector<double> y;  // one value per x = 0, 1, 2, ...
  unsigned char bgr[3] = {0, 0, 0};
  int thickness = 1;
};

struct PlotMarker {  // a vertical line at x
  std::string label;
  double x = 0.0;
  unsigned char bgr[3] = {0, 0, 0};
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotMarker> markers;
  int width = 900, height = 420;
};

// Writes the plot as PNG; throws std::runtime_error naming the file when it cannot.
void write_line_plot_png(const std::filesystem::path& file, const LinePlot& plot);

// Grouped bar chart, like thesis figures 5.1-5.4: a group of bars per method, a bar per scenario.
struct BarChart {
  std::string title, y_label;
  std::vector<std::string> groups;          // x axis (methods)
  std::vector<std::string> series;          // bars within a group (scenarios), with a legend
  std::vector<std::vector<double>> values;  // [series][group]; NaN: no bar (no value)
  int width = 900, height = 460;
};

// Text for SVG or HTML: <, >, & and " as entities (the SVG figures and the HTML report share it).
std::string xml_escape(const std::string& s);

// Writes <stem>.png (OpenCV) and <stem>.svg (vector, the same drawing); throws naming the file.
void write_bar_chart(const std::filesystem::path& stem, const BarChart& chart);

}  // namespace tb::reports
