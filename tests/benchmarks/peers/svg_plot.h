// A small SVG writer for rate-distortion plots: log-log axes with decade grid lines, one polyline
// with markers per series, horizontal reference lines (for lossless codecs) and a legend.
#pragma once

#include <string>
#include <vector>

namespace coddyac::bench {

struct PlotSeries {
  std::string label;
  std::string color;  // any SVG colour, e.g. "#d62728"
  std::vector<std::pair<double, double>> points;  // (x, y), both > 0; drawn sorted by x
};

struct PlotLine {  // a horizontal line at y across the plot
  std::string label;
  std::string color;
  double y = 0.0;
};

struct Plot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotLine> lines;
  int width = 820;
  int height = 520;
};

// The SVG document (log scales on both axes; points that are not > 0 are left out).
std::string render_svg(const Plot& plot);

}  // namespace coddyac::bench
