#include "svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace coddyac::bench {

namespace {

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", value);
  return buffer;
}

// "0.01", "0.1", "1", "10", "100": a decade's label without trailing zeros.
std::string decade_label(int exponent) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", exponent < 0 ? -exponent : 0, std::pow(10.0, exponent));
  return buffer;
}

// A log axis spanning whole decades around [lo, hi].
struct LogAxis {
  int first_decade = 0, last_decade = 1;
  double pixel_lo = 0, pixel_hi = 1;  // where first_decade and last_decade sit
  double map(double value) const {
    double t = (std::log10(value) - first_decade) / double(last_decade - first_decade);
    return pixel_lo + t * (pixel_hi - pixel_lo);
  }
};

LogAxis make_axis(double lo, double hi, double pixel_lo, double pixel_hi) {
  LogAxis axis;
  if (!(lo > 0) || !(hi >= lo)) lo = 1, hi = 10;
  axis.first_decade = int(std::floor(std::log10(lo) + 1e-9));
  axis.last_decade = int(std::ceil(std::log10(hi) - 1e-9));
  if (axis.last_decade <= axis.first_decade) axis.last_decade = axis.first_decade + 1;
  axis.pixel_lo = pixel_lo;
  axis.pixel_hi = pixel_hi;
  return axis;
}

}  // namespace

std::string render_svg(const Plot& plot) {
  const double left = 70, right = plot.width - 250.0, top = 40, bottom = plot.height - 55.0;
  double x_lo = std::numeric_limits<double>::max(), x_hi = 0, y_lo = std::numeric_limits<double>::max(), y_hi = 0;
  for (const PlotSeries& s : plot.series) {
    for (auto [x, y] : s.points) {
      if (!(x > 0) || !(y > 0)) continue;
      x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
    }
  }
  for (const PlotLine& line : plot.lines) {
    if (line.y > 0) y_lo = std::min(y_lo, line.y), y_hi = std::max(y_hi, line.y);
  }
  const LogAxis xa = make_axis(x_lo, x_hi, left, right);
  const LogAxis ya = make_axis(y_lo, y_hi, bottom, top);

  std::string svg;
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(plot.width) + "\" height=\"" +
         std::to_string(plot.height) + "\" viewBox=\"0 0 " + std::to_string(plot.width) + " " +
         std::to_string(plot.height) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"" + number((left + right) / 2) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" +
         escape(plot.title) + "</text>\n";

  // Grid: decades solid, 2..9 faint, with decade labels.
  for (int d = xa.first_decade; d <= xa.last_decade; ++d) {
    for (int m = 1; m <= (d == xa.last_decade ? 1 : 9); ++m) {
      double x = xa.map(m * std::pow(10.0, d));
      svg += "<line x1=\"" + number(x) + "\" y1=\"" + number(top) + "\" x2=\"" + number(x) + "\" y2=\"" + number(bottom) +
             "\" stroke=\"" + (m == 1 ? "#bbbbbb" : "#eeeeee") + "\"/>\n";
    }
    svg += "<text x=\"" + number(xa.map(std::pow(10.0, d))) + "\" y=\"" + number(bottom + 18) +
           "\" text-anchor=\"middle\">" + decade_label(d) + "</text>\n";
  }
  for (int d = ya.first_decade; d <= ya.last_decade; ++d) {
    for (int m = 1; m <= (d == ya.last_decade ? 1 : 9); ++m) {
      double y = ya.map(m * std::pow(10.0, d));
      svg += "<line x1=\"" + number(left) + "\" y1=\"" + number(y) + "\" x2=\"" + number(right) + "\" y2=\"" + number(y) +
             "\" stroke=\"" + (m == 1 ? "#bbbbbb" : "#eeeeee") + "\"/>\n";
    }
    svg += "<text x=\"" + number(left - 8) + "\" y=\"" + number(ya.map(std::pow(10.0, d)) + 4) +
           "\" text-anchor=\"end\">" + decade_label(d) + "</text>\n";
  }
  svg += "<rect x=\"" + number(left) + "\" y=\"" + number(top) + "\" width=\"" + number(right - left) + "\" height=\"" +
         number(bottom - top) + "\" fill=\"none\" stroke=\"black\"/>\n";
  svg += "<text x=\"" + number((left + right) / 2) + "\" y=\"" + number(plot.height - 15.0) +
         "\" text-anchor=\"middle\">" + escape(plot.x_label) + "</text>\n";
  svg += "<text transform=\"translate(18 " + number((top + bottom) / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         escape(plot.y_label) + "</text>\n";

  // Data, then the legend.
  double legend_y = top + 10;
  auto legend_entry = [&](const std::string& label, const std::string& color, bool dashed) {
    svg += "<line x1=\"" + number(right + 12) + "\" y1=\"" + number(legend_y) + "\" x2=\"" + number(right + 36) +
           "\" y2=\"" + number(legend_y) + "\" stroke=\"" + color + "\" stroke-width=\"2\"" +
           (dashed ? " stroke-dasharray=\"6 4\"" : "") + "/>\n";
    if (!dashed) {
      svg += "<circle cx=\"" + number(right + 24) + "\" cy=\"" + number(legend_y) + "\" r=\"3\" fill=\"" + color + "\"/>\n";
    }
    svg += "<text x=\"" + number(right + 42) + "\" y=\"" + number(legend_y + 4) + "\">" + escape(label) + "</text>\n";
    legend_y += 20;
  };
  for (const PlotLine& line : plot.lines) {
    if (!(line.y > 0)) continue;
    double y = ya.map(line.y);
    svg += "<line x1=\"" + number(left) + "\" y1=\"" + number(y) + "\" x2=\"" + number(right) + "\" y2=\"" + number(y) +
           "\" stroke=\"" + line.color + "\" stroke-width=\"2\" stroke-dasharray=\"6 4\"/>\n";
    legend_entry(line.label, line.color, true);
  }
  for (const PlotSeries& s : plot.series) {
    std::vector<std::pair<double, double>> points;
    for (auto point : s.points) {
      if (point.first > 0 && point.second > 0) points.push_back(point);
    }
    if (points.empty()) continue;
    std::sort(points.begin(), points.end());
    std::string path;
    for (auto [x, y] : points) path += number(xa.map(x)) + "," + number(ya.map(y)) + " ";
    svg += "<polyline fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"2\" points=\"" + path + "\"/>\n";
    for (auto [x, y] : points) {
      svg += "<circle cx=\"" + number(xa.map(x)) + "\" cy=\"" + number(ya.map(y)) + "\" r=\"3.5\" fill=\"" + s.color +
             "\"/>\n";
    }
    legend_entry(s.label, s.color, false);
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace coddyac::bench
