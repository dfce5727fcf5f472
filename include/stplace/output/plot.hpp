#pragma once
// Self-contained SVG figures (no plotting stack): a heat map with a colour
// bar, contours, polygons and labelled markers; a timeline strip; a line
// chart; a histogram. Plain data in, SVG text out; nothing here knows orbits.
#include <string>
#include <vector>

namespace stplace::plot {

/// Viridis (perceptually uniform), t in [0, 1] -> "#rrggbb".
std::string viridis(double t);

/// Escapes text for XML (& < > " ').
std::string xml_escape(const std::string& text);

/// A CSV field by RFC 4180: enclosed in double quotes, each quote doubled, when it holds a
/// comma, a quote, a CR or an LF (or when `always` asks); else as it is.
std::string csv_field(const std::string& text, bool always = false);

struct Point {
  double x = 0, y = 0;
};

struct Polygon {
  std::vector<Point> ring;
  std::string stroke = "#ffffff";
  std::string fill = "none";
  bool dashed = false;
};

struct Marker {
  Point at;
  std::string label;
  bool emphasised = false;
};

struct HeatMap {
  std::string title, subtitle;
  std::string x_label = "azimuth (deg)", y_label = "elevation (deg)";
  std::string value_label = "T_rel";
  std::vector<double> x, y;    ///< sample positions (the grid's axes)
  std::vector<double> values;  ///< by [ix * y.size() + iy]
  double vmin = 0, vmax = 1;
  std::vector<double> levels;  ///< contour levels
  double x_wrap = 0;           ///< > 0: polygons are also drawn shifted by +-x_wrap (azimuth seam)
  std::vector<Polygon> polygons;
  std::vector<Marker> markers;
  /// Cells drawn hatched over their colour (the spacecraft's structure), by [ix * y.size()
  /// + iy]; empty: none. `mask_label` says what the hatching means, under the plot.
  std::vector<char> masked;
  std::string mask_label;
  /// Cells masked 2: hatched lightly (a moving part there part of the time), with this label.
  std::string partial_label;
};
std::string heat_map_svg(const HeatMap& map);

struct Segment {
  double t0 = 0, t1 = 0;
  std::string color;
};
struct TimelineRow {
  std::string label;
  std::vector<Segment> segments;
};
struct LegendEntry {
  std::string label, color;
};
struct Timeline {
  std::string title, x_label = "time from the start (min)";
  double t_min = 0, t_max = 1;
  std::vector<TimelineRow> rows;
  std::vector<LegendEntry> legend;
};
std::string timeline_svg(const Timeline& timeline);

struct Series {
  std::string label, color = "#4e79a7";
  std::vector<Point> points;
  std::vector<Point> band_low, band_high;  ///< optional shaded band (e.g. quartiles), same x
};
struct LineChart {
  std::string title, x_label, y_label;
  bool log_x = false;  ///< logarithmic x axis (x > 0)
  std::vector<Series> series;
};
std::string line_chart_svg(const LineChart& chart);

struct Histogram {
  std::string title, x_label, y_label = "count";
  std::vector<double> edges;  ///< bin edges, size = counts.size() + 1
  std::vector<Series> bars;   ///< one series of counts per group: points[i].y = count of bin i
};
std::string histogram_svg(const Histogram& histogram);

/// Several complete SVG figures stacked into one, top to bottom.
std::string stack_vertically(const std::vector<std::string>& figures);

}  // namespace stplace::plot
