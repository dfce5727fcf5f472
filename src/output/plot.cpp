#include "stplace/output/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace stplace::plot {
namespace {

// Viridis at t = 0, 1/9, ..., 1 (matplotlib's colormap), interpolated linearly in sRGB.
constexpr unsigned char kViridis[10][3] = {
    {68, 1, 84},    {72, 40, 120},  {62, 73, 137},  {49, 104, 142}, {38, 130, 142},
    {31, 158, 137}, {53, 183, 121}, {110, 206, 88}, {181, 222, 43}, {253, 231, 37}};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  std::string s = b;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// A tick's label with as many decimals as its step needs, so that neighbouring ticks never
// read the same (a step of 0.005 over 1.98..2.01 gives 1.985, 1.99, 1.995, not 1.99 twice).
std::string tick_label(double v, double step) {
  const int decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 12);
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, std::abs(v) < 1e-9 * step ? 0.0 : v);
  std::string t = b;
  if (t.find('.') != std::string::npos) {
    while (t.back() == '0') t.pop_back();
    if (t.back() == '.') t.pop_back();
  }
  return t;
}

// The width a label takes in DejaVu Sans (the first of the figures' fonts and the widest
// of them), in pixels, from a generous mean advance of 0.62 em per character (0.68 bold):
// what the figures need to leave room for a legend or a title instead of cutting it off.
double text_width(const std::string& text, double font_px, bool bold = false) {
  std::size_t chars = 0;
  for (unsigned char c : text) chars += (c & 0xC0) != 0x80;  // UTF-8 code points
  return static_cast<double>(chars) * font_px * (bold ? 0.68 : 0.62);
}

// A "nice" tick step for a span (1, 2, 5 x 10^k, about 6 ticks).
double tick_step(double span) {
  const double raw = span / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}

// Degrees get 15/30/45-style ticks.
double degree_step(double span) {
  for (double s : {5.0, 10.0, 15.0, 30.0, 45.0, 60.0, 90.0})
    if (span / s <= 8.5) return s;
  return 90.0;
}

std::string header(double width, double height) {
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\""
    << num(height) << "\" viewBox=\"0 0 " << num(width) << " " << num(height)
    << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  return o.str();
}

struct Frame {
  double left = 0, top = 0, width = 0, height = 0;  ///< pixels
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;            ///< data range
  static Frame at(double left, double top, double width, double height) {
    Frame f;
    f.left = left;
    f.top = top;
    f.width = width;
    f.height = height;
    return f;
  }
  double px(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  double py(double y) const { return top + (y1 - y) / (y1 - y0) * height; }
};

void axes(std::ostringstream& o, const Frame& f, const std::string& x_label,
          const std::string& y_label, bool degrees, bool x_ticks = true) {
  const double xs = degrees ? degree_step(f.x1 - f.x0) : tick_step(f.x1 - f.x0);
  const double ys = degrees ? degree_step(f.y1 - f.y0) : tick_step(f.y1 - f.y0);
  o << "<g class=\"axes\" stroke=\"#333\" fill=\"none\">\n";
  o << "<rect x=\"" << num(f.left) << "\" y=\"" << num(f.top) << "\" width=\"" << num(f.width)
    << "\" height=\"" << num(f.height) << "\"/>\n";
  for (double x = std::ceil(f.x0 / xs - 1e-9) * xs; x_ticks && x <= f.x1 + 1e-9; x += xs)
    o << "<line x1=\"" << num(f.px(x)) << "\" y1=\"" << num(f.top + f.height) << "\" x2=\""
      << num(f.px(x)) << "\" y2=\"" << num(f.top + f.height + 5) << "\"/>\n";
  for (double y = std::ceil(f.y0 / ys - 1e-9) * ys; y <= f.y1 + 1e-9; y += ys)
    o << "<line x1=\"" << num(f.left - 5) << "\" y1=\"" << num(f.py(y)) << "\" x2=\"" << num(f.left)
      << "\" y2=\"" << num(f.py(y)) << "\"/>\n";
  o << "</g>\n<g class=\"tick-labels\" fill=\"#222\">\n";
  for (double x = std::ceil(f.x0 / xs - 1e-9) * xs; x_ticks && x <= f.x1 + 1e-9; x += xs)
    o << "<text x=\"" << num(f.px(x)) << "\" y=\"" << num(f.top + f.height + 18)
      << "\" text-anchor=\"middle\">" << tick_label(x, xs) << "</text>\n";
  for (double y = std::ceil(f.y0 / ys - 1e-9) * ys; y <= f.y1 + 1e-9; y += ys)
    o << "<text x=\"" << num(f.left - 8) << "\" y=\"" << num(f.py(y) + 4)
      << "\" text-anchor=\"end\">" << tick_label(y, ys) << "</text>\n";
  o << "</g>\n";
  o << "<text x=\"" << num(f.left + f.width / 2) << "\" y=\"" << num(f.top + f.height + 38)
    << "\" text-anchor=\"middle\" font-size=\"13\">" << xml_escape(x_label) << "</text>\n";
  o << "<text transform=\"translate(" << num(f.left - 48) << "," << num(f.top + f.height / 2)
    << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"13\">" << xml_escape(y_label)
    << "</text>\n";
}

void title(std::ostringstream& o, double x, const std::string& t, const std::string& sub) {
  o << "<text x=\"" << num(x) << "\" y=\"22\" font-size=\"15\" font-weight=\"bold\">"
    << xml_escape(t) << "</text>\n";
  if (!sub.empty())
    o << "<text x=\"" << num(x) << "\" y=\"40\" font-size=\"12\" fill=\"#444\">" << xml_escape(sub)
      << "</text>\n";
}

// Marching squares: the segments of the level set value = level on the sample grid.
void contour(std::ostringstream& path, const HeatMap& m, const Frame& f, double level) {
  const std::size_t nx = m.x.size(), ny = m.y.size();
  auto v = [&](std::size_t i, std::size_t j) { return m.values[i * ny + j]; };
  auto edge = [&](std::size_t i0, std::size_t j0, std::size_t i1, std::size_t j1) {
    const double a = v(i0, j0), b = v(i1, j1);
    const double t = (level - a) / (b - a);
    return Point{f.px(m.x[i0] + t * (m.x[i1] - m.x[i0])), f.py(m.y[j0] + t * (m.y[j1] - m.y[j0]))};
  };
  for (std::size_t i = 0; i + 1 < nx; ++i)
    for (std::size_t j = 0; j + 1 < ny; ++j) {
      // Corners counter-clockwise: (i,j) (i+1,j) (i+1,j+1) (i,j+1).
      const bool c0 = v(i, j) >= level, c1 = v(i + 1, j) >= level, c2 = v(i + 1, j + 1) >= level,
                 c3 = v(i, j + 1) >= level;
      const int code = c0 | (c1 << 1) | (c2 << 2) | (c3 << 3);
      if (code == 0 || code == 15) continue;
      std::vector<Point> crossings;
      if (c0 != c1) crossings.push_back(edge(i, j, i + 1, j));
      if (c1 != c2) crossings.push_back(edge(i + 1, j, i + 1, j + 1));
      if (c2 != c3) crossings.push_back(edge(i + 1, j + 1, i, j + 1));
      if (c3 != c0) crossings.push_back(edge(i, j + 1, i, j));
      auto segment = [&](Point a, Point b) {
        path << "M" << num(a.x) << " " << num(a.y) << "L" << num(b.x) << " " << num(b.y);
      };
      if (crossings.size() == 2) {
        segment(crossings[0], crossings[1]);
      } else if (crossings.size() == 4) {
        // Saddle: the centre value decides which corners connect.
        const double centre = 0.25 * (v(i, j) + v(i + 1, j) + v(i + 1, j + 1) + v(i, j + 1));
        if ((centre >= level) == c0) {
          segment(crossings[0], crossings[1]);
          segment(crossings[2], crossings[3]);
        } else {
          segment(crossings[0], crossings[3]);
          segment(crossings[1], crossings[2]);
        }
      }
    }
}

}  // namespace

std::string viridis(double t) {
  if (!std::isfinite(t)) return "#bbbbbb";
  t = std::clamp(t, 0.0, 1.0) * 9.0;
  const int i = std::min(8, static_cast<int>(t));
  const double u = t - i;
  char b[8];
  std::snprintf(
      b, sizeof b, "#%02x%02x%02x",
      static_cast<int>(std::lround(kViridis[i][0] + u * (kViridis[i + 1][0] - kViridis[i][0]))),
      static_cast<int>(std::lround(kViridis[i][1] + u * (kViridis[i + 1][1] - kViridis[i][1]))),
      static_cast<int>(std::lround(kViridis[i][2] + u * (kViridis[i + 1][2] - kViridis[i][2]))));
  return b;
}

std::string csv_field(const std::string& text, bool always) {
  if (!always && text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

// The heat map's plot frame: the cells' extent (the whole circle when the azimuths
// wrap), 720 px wide, its height in proportion within [200, 560] px.
Frame heat_map_frame(const HeatMap& m) {
  const std::size_t nx = m.x.size(), ny = m.y.size();
  const double dx = nx > 1 ? m.x[1] - m.x[0] : 1.0, dy = ny > 1 ? m.y[1] - m.y[0] : 1.0;
  Frame f;
  f.x0 = m.x.front() - dx / 2;
  f.x1 = m.x.back() + dx / 2;
  f.y0 = std::max(-90.0, m.y.front() - dy / 2);
  f.y1 = std::min(90.0, m.y.back() + dy / 2);
  const bool full_circle = m.x_wrap > 0 && std::abs((f.x1 - f.x0) - m.x_wrap) < dx;
  if (full_circle) {
    f.x0 = -m.x_wrap / 2;
    f.x1 = m.x_wrap / 2;
  }
  f.left = 70;
  f.top = 56;
  f.width = 720;
  f.height = std::clamp(720.0 * (f.y1 - f.y0) / (f.x1 - f.x0), 200.0, 560.0);
  return f;
}

double value_span(const HeatMap& m) {
  return m.vmax > m.vmin ? m.vmax - m.vmin : 1.0;
}

// The cells, merged along azimuth where the quantised colour repeats (compact and crisp).
void heat_map_cells(std::ostream& o, const HeatMap& m, const Frame& f) {
  const std::size_t nx = m.x.size(), ny = m.y.size();
  const double dx = nx > 1 ? m.x[1] - m.x[0] : 1.0, dy = ny > 1 ? m.y[1] - m.y[0] : 1.0;
  const bool full_circle = m.x_wrap > 0 && f.x0 == -m.x_wrap / 2 && f.x1 == m.x_wrap / 2;
  const double span = value_span(m);
  auto level_of = [&](double v) {
    return std::isfinite(v)
               ? static_cast<int>(std::lround(std::clamp((v - m.vmin) / span, 0.0, 1.0) * 255))
               : -1;
  };
  o << "<g class=\"cells\" clip-path=\"url(#plot-area)\" shape-rendering=\"crispEdges\">\n";
  for (std::size_t j = 0; j < ny; ++j) {
    const double y_top = f.py(std::min(f.y1, m.y[j] + dy / 2));
    const double y_bottom = f.py(std::max(f.y0, m.y[j] - dy / 2));
    std::size_t i = 0;
    while (i < nx) {
      const int level = level_of(m.values[i * ny + j]);
      std::size_t end = i + 1;
      while (end < nx && level_of(m.values[end * ny + j]) == level) ++end;
      const double x_left = f.px(m.x[i] - dx / 2), x_right = f.px(m.x[end - 1] + dx / 2);
      o << "<rect x=\"" << num(x_left) << "\" y=\"" << num(y_top) << "\" width=\""
        << num(x_right - x_left + 0.3) << "\" height=\"" << num(y_bottom - y_top + 0.3)
        << "\" fill=\"" << (level < 0 ? "#bbbbbb" : viridis(level / 255.0)) << "\"/>\n";
      i = end;
    }
    if (full_circle) {  // the first column again past the seam, so that no strip stays empty
      const int level = level_of(m.values[j]);
      const double x_left = f.px(m.x[0] + m.x_wrap - dx / 2);
      o << "<rect x=\"" << num(x_left) << "\" y=\"" << num(y_top) << "\" width=\""
        << num(f.px(m.x[0] + m.x_wrap + dx / 2) - x_left) << "\" height=\""
        << num(y_bottom - y_top + 0.3) << "\" fill=\""
        << (level < 0 ? "#bbbbbb" : viridis(level / 255.0)) << "\"/>\n";
    }
  }
  o << "</g>\n";
}

void heat_map_contours(std::ostream& o, const HeatMap& m, const Frame& f) {
  const double span = value_span(m);
  if (m.x.size() > 1 && m.y.size() > 1 && !m.levels.empty()) {
    o << "<g class=\"contours\" clip-path=\"url(#plot-area)\" fill=\"none\" "
         "stroke-width=\"1.2\">\n";
    for (double level : m.levels) {
      std::ostringstream path;
      contour(path, m, f, level);
      const bool light = (level - m.vmin) / span < 0.6;
      o << "<path class=\"contour\" data-level=\"" << num(level) << "\" stroke=\""
        << (light ? "#ffffff" : "#222222") << "\" d=\"" << path.str() << "\"/>\n";
    }
    o << "</g>\n";
  }
}

// The polygons (regions and their holes), repeated across the seam.
// The masked cells, hatched, in runs along azimuth; and what the hatching means.
void heat_map_mask(std::ostream& o, const HeatMap& m, const Frame& f) {
  if (m.masked.empty()) return;
  const std::size_t nx = m.x.size(), ny = m.y.size();
  const double dx = nx > 1 ? m.x[1] - m.x[0] : 1.0, dy = ny > 1 ? m.y[1] - m.y[0] : 1.0;
  o << "<g class=\"mask\" clip-path=\"url(#plot-area)\">\n";
  for (std::size_t j = 0; j < ny; ++j) {
    const double y_top = f.py(std::min(f.y1, m.y[j] + dy / 2));
    const double y_bottom = f.py(std::max(f.y0, m.y[j] - dy / 2));
    for (std::size_t i = 0; i < nx;) {
      const char kind = m.masked[i * ny + j];
      if (!kind) {
        ++i;
        continue;
      }
      std::size_t end = i + 1;
      while (end < nx && m.masked[end * ny + j] == kind) ++end;
      const double x_left = f.px(m.x[i] - dx / 2), x_right = f.px(m.x[end - 1] + dx / 2);
      o << "<rect x=\"" << num(x_left) << "\" y=\"" << num(y_top) << "\" width=\""
        << num(x_right - x_left) << "\" height=\"" << num(y_bottom - y_top) << "\" fill=\""
        << (kind == 1 ? "url(#hatch)" : "url(#hatch-light)") << "\"/>\n";
      i = end;
    }
  }
  o << "</g>\n";
  o << "<rect x=\"" << num(f.left) << "\" y=\"" << num(f.top + f.height + 40)
    << "\" width=\"22\" height=\"12\" fill=\"url(#hatch)\" stroke=\"#444\"/>\n"
    << "<text x=\"" << num(f.left + 28) << "\" y=\"" << num(f.top + f.height + 50)
    << "\" font-size=\"11\" fill=\"#444\">" << xml_escape(m.mask_label) << "</text>\n";
  if (!m.partial_label.empty())
    o << "<rect x=\"" << num(f.left) << "\" y=\"" << num(f.top + f.height + 56)
      << "\" width=\"22\" height=\"12\" fill=\"#8a8a8a\"/>"  // the light hatch shows on grey
      << "<rect x=\"" << num(f.left) << "\" y=\"" << num(f.top + f.height + 56)
      << "\" width=\"22\" height=\"12\" fill=\"url(#hatch-light)\" stroke=\"#444\"/>\n"
      << "<text x=\"" << num(f.left + 28) << "\" y=\"" << num(f.top + f.height + 66)
      << "\" font-size=\"11\" fill=\"#444\">" << xml_escape(m.partial_label) << "</text>\n";
}

void heat_map_polygons(std::ostream& o, const HeatMap& m, const Frame& f) {
  o << "<g class=\"regions\" clip-path=\"url(#plot-area)\" stroke-width=\"2\">\n";
  for (const Polygon& p : m.polygons) {
    for (double shift :
         m.x_wrap > 0 ? std::vector<double>{-m.x_wrap, 0.0, m.x_wrap} : std::vector<double>{0.0}) {
      o << "<polygon class=\"region\" points=\"";
      for (const Point& q : p.ring) o << num(f.px(q.x + shift)) << "," << num(f.py(q.y)) << " ";
      o << "\" fill=\"" << p.fill << "\" stroke=\"" << p.stroke << "\""
        << (p.dashed ? " stroke-dasharray=\"6 4\"" : "") << "/>\n";
    }
  }
  o << "</g>\n";
}

void heat_map_markers(std::ostream& o, const HeatMap& m, const Frame& f) {
  o << "<g class=\"markers\">\n";
  for (const Marker& k : m.markers) {
    const double x = f.px(k.at.x), y = f.py(k.at.y);
    o << "<g class=\"marker\" data-az=\"" << num(k.at.x) << "\" data-el=\"" << num(k.at.y) << "\">";
    if (k.emphasised)
      o << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y)
        << "\" r=\"9\" fill=\"none\" stroke=\"#ff2d55\" stroke-width=\"2.5\"/>";
    o << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y)
      << "\" r=\"4.5\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"1.5\"/>";
    const bool right_half = x > f.left + f.width * 0.85;
    o << "<text x=\"" << num(right_half ? x - 12 : x + 12) << "\" y=\"" << num(y - 8)
      << "\" text-anchor=\"" << (right_half ? "end" : "start")
      << "\" font-weight=\"bold\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"3\" "
         "paint-order=\"stroke\">"
      << xml_escape(k.label) << "</text></g>\n";
  }
  o << "</g>\n";
}

// The colour bar at the right, with its ticks, the contour levels and the value's name.
void heat_map_colour_bar(std::ostream& o, const HeatMap& m, const Frame& f, double W) {
  const double span = value_span(m);
  const double bx = f.left + f.width + 30, bw = 18;
  o << "<defs><linearGradient id=\"colour-scale\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
  for (int s = 0; s <= 20; ++s)
    o << "<stop offset=\"" << num(s / 20.0) << "\" stop-color=\"" << viridis(s / 20.0) << "\"/>";
  o << "</linearGradient></defs>\n";
  o << "<g class=\"colour-bar\"><rect x=\"" << num(bx) << "\" y=\"" << num(f.top) << "\" width=\""
    << num(bw) << "\" height=\"" << num(f.height)
    << "\" fill=\"url(#colour-scale)\" stroke=\"#333\"/>\n";
  const double step = tick_step(span);
  for (double v = std::ceil(m.vmin / step - 1e-9) * step; v <= m.vmax + 1e-9; v += step) {
    const double y = f.top + (m.vmax - v) / span * f.height;
    o << "<line x1=\"" << num(bx + bw) << "\" y1=\"" << num(y) << "\" x2=\"" << num(bx + bw + 5)
      << "\" y2=\"" << num(y) << "\" stroke=\"#333\"/><text x=\"" << num(bx + bw + 8) << "\" y=\""
      << num(y + 4) << "\">" << tick_label(v, step) << "</text>\n";
  }
  for (double level : m.levels) {
    const double y = f.top + (m.vmax - level) / span * f.height;
    o << "<line x1=\"" << num(bx) << "\" y1=\"" << num(y) << "\" x2=\"" << num(bx + bw)
      << "\" y2=\"" << num(y) << "\" stroke=\"#ffffff\" stroke-width=\"1.5\"/>\n";
  }
  o << "<text transform=\"translate(" << num(bx + bw + 62) << "," << num(f.top + f.height / 2)
    << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"13\">" << xml_escape(m.value_label)
    << "</text>\n";
  if (!m.levels.empty()) {
    std::string list;
    for (double level : m.levels) list += (list.empty() ? "" : ", ") + num(level);
    o << "<text x=\"" << num(W - 8) << "\" y=\"" << num(f.top + f.height + 36)
      << "\" text-anchor=\"end\" font-size=\"11\" fill=\"#444\">contours at " << xml_escape(list)
      << "</text>\n";
  }
  o << "</g>\n";
}

}  // namespace

std::string heat_map_svg(const HeatMap& m) {
  const Frame f = heat_map_frame(m);
  const double W =
      std::ceil(std::max({f.left + f.width + 130, f.left + text_width(m.title, 15, true) + 12,
                          f.left + text_width(m.subtitle, 12) + 12}));
  const double H = f.top + f.height + (m.partial_label.empty() ? 60 : 76);
  std::ostringstream o;
  o << header(W, H);
  title(o, f.left, m.title, m.subtitle);
  o << "<defs><clipPath id=\"plot-area\"><rect x=\"" << num(f.left) << "\" y=\"" << num(f.top)
    << "\" width=\"" << num(f.width) << "\" height=\"" << num(f.height) << "\"/></clipPath>"
    << "<pattern id=\"hatch\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" "
       "patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\"#000000\" "
       "fill-opacity=\"0.35\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" stroke=\"#ffffff\" "
       "stroke-width=\"1.5\"/></pattern>"
       "<pattern id=\"hatch-light\" width=\"8\" height=\"8\" patternUnits=\"userSpaceOnUse\" "
       "patternTransform=\"rotate(-45)\"><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" "
       "stroke=\"#ffffff\" stroke-width=\"1.2\" stroke-opacity=\"0.8\"/></pattern></defs>\n";
  heat_map_cells(o, m, f);
  heat_map_mask(o, m, f);
  heat_map_contours(o, m, f);
  heat_map_polygons(o, m, f);
  axes(o, f, m.x_label, m.y_label, true);
  heat_map_markers(o, m, f);
  heat_map_colour_bar(o, m, f, W);
  o << "</svg>\n";
  return o.str();
}

std::string timeline_svg(const Timeline& t) {
  const double row_h = 22, gap = 6, label_w = 120;
  Frame f;
  f.left = label_w + 10;
  f.top = 50;
  f.width = 780;
  f.height = static_cast<double>(t.rows.size()) * (row_h + gap);
  f.x0 = t.t_min;
  f.x1 = t.t_max;
  f.y0 = 0;
  f.y1 = 1;
  const double legend_y = f.top + f.height + 52;
  // The legend in as many lines as the plot's width needs (an entry is 30 px plus its
  // label): where each entry goes, and how many lines.
  std::vector<std::pair<double, double>> legend_at;
  double lx = f.left, ly = legend_y;
  for (const LegendEntry& e : t.legend) {
    const double w = 30 + text_width(e.label, 12);
    if (lx > f.left && lx + w - 10 > f.left + f.width) lx = f.left, ly += 22;
    legend_at.emplace_back(lx, ly);
    lx += w;
  }
  const double W =
      std::ceil(std::max(f.left + f.width + 30, 10 + text_width(t.title, 15, true) + 12));
  const double H = ly + 30;
  std::ostringstream o;
  o << header(W, H);
  title(o, 10, t.title, "");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const double y = f.top + static_cast<double>(r) * (row_h + gap);
    o << "<g class=\"row\" data-label=\"" << xml_escape(t.rows[r].label) << "\">";
    o << "<text x=\"" << num(label_w) << "\" y=\"" << num(y + row_h * 0.7)
      << "\" text-anchor=\"end\">" << xml_escape(t.rows[r].label) << "</text>";
    o << "<rect x=\"" << num(f.left) << "\" y=\"" << num(y) << "\" width=\"" << num(f.width)
      << "\" height=\"" << num(row_h) << "\" fill=\"#f2f2f2\"/>";
    for (const Segment& s : t.rows[r].segments) {
      const double x0 = f.px(std::max(s.t0, t.t_min)), x1 = f.px(std::min(s.t1, t.t_max));
      if (x1 <= x0) continue;
      o << "<rect x=\"" << num(x0) << "\" y=\"" << num(y) << "\" width=\"" << num(x1 - x0 + 0.2)
        << "\" height=\"" << num(row_h) << "\" fill=\"" << s.color << "\"/>";
    }
    o << "</g>\n";
  }
  // Time axis.
  const double step = tick_step(t.t_max - t.t_min);
  const double base = f.top + f.height;
  o << "<g class=\"axes\" stroke=\"#333\"><line x1=\"" << num(f.left) << "\" y1=\"" << num(base)
    << "\" x2=\"" << num(f.left + f.width) << "\" y2=\"" << num(base) << "\"/>";
  for (double x = std::ceil(t.t_min / step - 1e-9) * step; x <= t.t_max + 1e-9; x += step)
    o << "<line x1=\"" << num(f.px(x)) << "\" y1=\"" << num(base) << "\" x2=\"" << num(f.px(x))
      << "\" y2=\"" << num(base + 5) << "\"/>";
  o << "</g>\n<g fill=\"#222\">";
  for (double x = std::ceil(t.t_min / step - 1e-9) * step; x <= t.t_max + 1e-9; x += step)
    o << "<text x=\"" << num(f.px(x)) << "\" y=\"" << num(base + 18) << "\" text-anchor=\"middle\">"
      << tick_label(x, step) << "</text>";
  o << "</g>\n<text x=\"" << num(f.left + f.width / 2) << "\" y=\"" << num(base + 36)
    << "\" text-anchor=\"middle\" font-size=\"13\">" << xml_escape(t.x_label) << "</text>\n";
  o << "<g class=\"legend\">";
  for (std::size_t i = 0; i < t.legend.size(); ++i) {
    const LegendEntry& e = t.legend[i];
    const auto [ex, ey] = legend_at[i];
    o << "<rect x=\"" << num(ex) << "\" y=\"" << num(ey - 11)
      << "\" width=\"14\" height=\"14\" fill=\"" << e.color << "\" stroke=\"#555\"/><text x=\""
      << num(ex + 19) << "\" y=\"" << num(ey) << "\">" << xml_escape(e.label) << "</text>";
  }
  o << "</g>\n</svg>\n";
  return o.str();
}

namespace {

// x as the chart draws it: its decimal logarithm on a log axis.
double chart_x(const LineChart& c, double x) {
  return c.log_x ? std::log10(x) : x;
}

// The frame's ranges: every drawable point inside, y padded by 5 %.
void fit_line_chart(const LineChart& c, Frame& f) {
  auto tx = [&](double x) { return chart_x(c, x); };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Series& s : c.series)
    for (const Point& p : s.points) {
      if (!std::isfinite(p.y) || (c.log_x && p.x <= 0)) continue;
      x0 = std::min(x0, tx(p.x));
      x1 = std::max(x1, tx(p.x));
      y0 = std::min(y0, p.y);
      y1 = std::max(y1, p.y);
    }
  if (x0 > x1) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 == x0) x1 = x0 + 1;
  const double pad = y1 > y0 ? 0.05 * (y1 - y0) : 0.5;
  f.x0 = x0;
  f.x1 = x1;
  f.y0 = y0 - pad;
  f.y1 = y1 + pad;
}

// Each series' shaded band between band_low and band_high, under the lines.
void draw_bands(std::ostringstream& o, const LineChart& c, const Frame& f) {
  auto tx = [&](double x) { return chart_x(c, x); };
  for (const Series& s : c.series) {
    if (s.band_low.empty() || s.band_low.size() != s.band_high.size()) continue;
    o << "<polygon class=\"band\" fill=\"" << s.color
      << "\" fill-opacity=\"0.18\" stroke=\"none\" points=\"";
    for (const Point& p : s.band_high)
      if (std::isfinite(p.y) && !(c.log_x && p.x <= 0))
        o << num(f.px(tx(p.x))) << "," << num(f.py(p.y)) << " ";
    for (auto p = s.band_low.rbegin(); p != s.band_low.rend(); ++p)
      if (std::isfinite(p->y) && !(c.log_x && p->x <= 0))
        o << num(f.px(tx(p->x))) << "," << num(f.py(p->y)) << " ";
    o << "\"/>\n";
  }
}

// Each series as a polyline; a point without a value breaks it.
void draw_lines(std::ostringstream& o, const LineChart& c, const Frame& f) {
  auto tx = [&](double x) { return chart_x(c, x); };
  for (const Series& s : c.series) {
    std::string points;
    auto flush = [&] {
      if (!points.empty())
        o << "<polyline class=\"series\" fill=\"none\" stroke=\"" << s.color
          << "\" stroke-width=\"2\" points=\"" << points << "\"/>\n";
      points.clear();
    };
    for (const Point& p : s.points) {
      if (c.log_x && p.x <= 0) continue;
      if (!std::isfinite(p.y)) {
        flush();
        continue;
      }
      points += num(f.px(tx(p.x))) + "," + num(f.py(p.y)) + " ";
    }
    flush();
  }
}

// The axes; on a log x axis, the decades and their 2x and 5x marks, labelled with the value.
void draw_line_chart_axes(std::ostringstream& o, const LineChart& c, const Frame& f) {
  const double x0 = f.x0, x1 = f.x1;
  if (c.log_x) {
    axes(o, f, c.x_label, c.y_label, false, false);
    o << "<g class=\"log-ticks\" fill=\"#222\" stroke=\"#333\">";
    for (double decade = std::pow(10.0, std::floor(x0)); std::log10(decade) <= x1 + 1e-9;
         decade *= 10)
      for (double m : {1.0, 2.0, 5.0}) {
        const double v = decade * m, lx = std::log10(v);
        if (lx < x0 - 1e-9 || lx > x1 + 1e-9) continue;
        o << "<line x1=\"" << num(f.px(lx)) << "\" y1=\"" << num(f.top + f.height) << "\" x2=\""
          << num(f.px(lx)) << "\" y2=\"" << num(f.top + f.height + 5)
          << "\"/><text stroke=\"none\" x=\"" << num(f.px(lx)) << "\" y=\""
          << num(f.top + f.height + 18) << "\" text-anchor=\"middle\">" << num(v) << "</text>";
      }
    o << "</g>\n";
  } else {
    axes(o, f, c.x_label, c.y_label, false);
  }
}

// The legend, right of the frame: a line of each series' colour and its label.
void draw_line_legend(std::ostringstream& o, const LineChart& c, const Frame& f) {
  double ly = f.top + 10;
  for (const Series& s : c.series) {
    o << "<line x1=\"" << num(f.left + f.width + 15) << "\" y1=\"" << num(ly) << "\" x2=\""
      << num(f.left + f.width + 35) << "\" y2=\"" << num(ly) << "\" stroke=\"" << s.color
      << "\" stroke-width=\"2\"/><text x=\"" << num(f.left + f.width + 40) << "\" y=\""
      << num(ly + 4) << "\">" << xml_escape(s.label) << "</text>\n";
    ly += 18;
  }
}

// The width of a chart whose legend (labels from legend_x on) and title (from the frame's
// left edge) must both fit, and at least the frame plus min_margin.
double chart_width(const Frame& f, double min_margin, double legend_x,
                   const std::vector<Series>& legend, const std::string& title) {
  double w = std::max(f.left + f.width + min_margin, f.left + text_width(title, 15, true) + 12);
  for (const Series& s : legend) w = std::max(w, legend_x + text_width(s.label, 12) + 12);
  return std::ceil(w);
}

}  // namespace

std::string line_chart_svg(const LineChart& c) {
  Frame f = Frame::at(80, 50, 640, 300);
  fit_line_chart(c, f);
  std::ostringstream o;
  o << header(chart_width(f, 180, f.left + f.width + 40, c.series, c.title), f.top + f.height + 60);
  title(o, f.left, c.title, "");
  draw_bands(o, c, f);
  draw_lines(o, c, f);
  draw_line_chart_axes(o, c, f);
  draw_line_legend(o, c, f);
  o << "</svg>\n";
  return o.str();
}

std::string histogram_svg(const Histogram& h) {
  Frame f = Frame::at(70, 50, 640, 260);
  double top = 1;
  for (const Series& s : h.bars)
    for (const Point& p : s.points) top = std::max(top, p.y);
  f.x0 = h.edges.empty() ? 0 : h.edges.front();
  f.x1 = h.edges.empty() ? 1 : h.edges.back();
  f.y0 = 0;
  f.y1 = top * 1.08;
  std::ostringstream o;
  o << header(chart_width(f, 170, f.left + f.width + 35, h.bars, h.title), f.top + f.height + 60);
  title(o, f.left, h.title, "");
  const double groups = static_cast<double>(std::max<std::size_t>(1, h.bars.size()));
  for (std::size_t g = 0; g < h.bars.size(); ++g) {
    o << "<g class=\"bars\" fill=\"" << h.bars[g].color << "\">";
    for (std::size_t i = 0; i < h.bars[g].points.size() && i + 1 < h.edges.size(); ++i) {
      const double a = f.px(h.edges[i]), b = f.px(h.edges[i + 1]);
      const double w = (b - a) / groups;
      const double y = f.py(h.bars[g].points[i].y);
      o << "<rect x=\"" << num(a + static_cast<double>(g) * w + 0.5) << "\" y=\"" << num(y)
        << "\" width=\"" << num(std::max(0.5, w - 1.0)) << "\" height=\""
        << num(f.top + f.height - y) << "\"/>";
    }
    o << "</g>\n";
  }
  axes(o, f, h.x_label, h.y_label, false);
  double ly = f.top + 10;
  for (const Series& s : h.bars) {
    o << "<rect x=\"" << num(f.left + f.width + 15) << "\" y=\"" << num(ly - 9)
      << "\" width=\"14\" height=\"14\" fill=\"" << s.color << "\"/><text x=\""
      << num(f.left + f.width + 35) << "\" y=\"" << num(ly + 3) << "\">" << xml_escape(s.label)
      << "</text>\n";
    ly += 20;
  }
  o << "</svg>\n";
  return o.str();
}

std::string stack_vertically(const std::vector<std::string>& figures) {
  auto attribute = [](const std::string& svg, const std::string& name) {
    const std::size_t at = svg.find(" " + name + "=\"");
    if (at == std::string::npos) return 0.0;
    return std::stod(svg.substr(at + name.size() + 3));
  };
  double width = 0, height = 0;
  for (const std::string& f : figures) {
    width = std::max(width, attribute(f, "width"));
    height += attribute(f, "height");
  }
  std::ostringstream o;
  o << header(width, height);
  double y = 0;
  for (const std::string& f : figures) {
    // Nested <svg> elements keep each figure's own coordinates; only the offset changes.
    o << "<svg x=\"0\" y=\"" << num(y) << "\"" << f.substr(f.find("<svg") + 4);
    y += attribute(f, "height");
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace stplace::plot
