#pragma once

// Small line plots rendered with OpenCV's drawing functions (PNG), for the per-patient figures
// (the closest-region area curve of thesis figure 4.7). The report's figures are gnuplot's
// (reports/gnuplot.hpp).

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

// Text for SVG or HTML: <, >, & and " as entities (the SVG figures and the HTML report share it).
std::string xml_escape(const std::string& s);

}  // namespace tb::reports
