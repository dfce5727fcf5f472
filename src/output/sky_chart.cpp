// docs/model.md 21's sky picture: the catalogue in equatorial coordinates with the heads'
// boresight tracks.
#include "stplace/output/sky_chart.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "output/format.hpp"
#include "stplace/model/constants.hpp"
#include "stplace/output/plot.hpp"

namespace stplace {
namespace {

using format::fmt;

constexpr double kLeft = 70, kTop = 60, kWidth = 840, kHeight = 420;
const char* kTrackColours[] = {"#ff6b6b", "#4dabf7", "#69db7c", "#da77f2",
                               "#ffa94d", "#e599f7", "#f783ac", "#3bc9db"};

double px(double ra_rad) {
  return kLeft + kWidth * (1 - ra_rad / (2 * kPi));
}
double py(double dec_rad) {
  return kTop + kHeight * (0.5 - dec_rad / kPi);
}

double wrap(double ra) {
  ra = std::fmod(ra, 2 * kPi);
  return ra < 0 ? ra + 2 * kPi : ra;
}

// The galactic plane (b = 0) in J2000 right ascension and declination: the equatorial
// direction of galactic (cos l, sin l, 0) through the rows of the J2000-to-galactic
// rotation (ESA 1997, The Hipparcos Catalogue, vol. 1, section 1.5.3).
std::vector<SkyChart::Point> galactic_plane() {
  const double x[3] = {-0.0548755604, -0.8734370902, -0.4838350155};
  const double y[3] = {0.4941094279, -0.4448296300, 0.7469822445};
  std::vector<SkyChart::Point> out;
  for (int l = 0; l <= 720; ++l) {
    const double a = l * 0.5 * kDeg, c = std::cos(a), s = std::sin(a);
    const double vx = c * x[0] + s * y[0], vy = c * x[1] + s * y[1], vz = c * x[2] + s * y[2];
    out.push_back({wrap(std::atan2(vy, vx)), std::asin(std::clamp(vz, -1.0, 1.0)), false});
  }
  return out;
}

// The angle between two points of the sky, rad.
double separation(const SkyChart::Point& a, const SkyChart::Point& b) {
  const double c = std::sin(a.dec_rad) * std::sin(b.dec_rad) +
                   std::cos(a.dec_rad) * std::cos(b.dec_rad) * std::cos(a.ra_rad - b.ra_rad);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// A polyline through the points, broken where the track crosses right ascension 0 and where
// it jumps (a retarget: the attitude turned further than `jump` between two steps).
void polyline(std::ostream& o, const std::vector<SkyChart::Point>& points, const char* style,
              double jump = kPi) {
  std::string run;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0 && (std::abs(points[i].ra_rad - points[i - 1].ra_rad) > kPi ||
                  separation(points[i], points[i - 1]) > jump)) {
      o << "<polyline points=\"" << run << "\" " << style << "/>\n";
      run.clear();
    }
    run += fmt("%.1f,", px(points[i].ra_rad)) + fmt("%.1f ", py(points[i].dec_rad));
  }
  if (!run.empty()) o << "<polyline points=\"" << run << "\" " << style << "/>\n";
}

void grid(std::ostream& o) {
  for (int h = 0; h <= 24; h += 2) {
    const double x = px(h * 15 * kDeg);
    o << "<line x1=\"" << fmt("%.1f", x) << "\" y1=\"" << kTop << "\" x2=\"" << fmt("%.1f", x)
      << "\" y2=\"" << kTop + kHeight << "\" stroke=\"#33415c\" stroke-width=\"0.6\"/>\n"
      << "<text x=\"" << fmt("%.1f", x) << "\" y=\"" << kTop + kHeight + 16
      << "\" font-size=\"11\" text-anchor=\"middle\">" << h << "h</text>\n";
  }
  for (int d = -90; d <= 90; d += 30) {
    const double y = py(d * kDeg);
    o << "<line x1=\"" << kLeft << "\" y1=\"" << fmt("%.1f", y) << "\" x2=\"" << kLeft + kWidth
      << "\" y2=\"" << fmt("%.1f", y) << "\" stroke=\"#33415c\" stroke-width=\"0.6\"/>\n"
      << "<text x=\"" << kLeft - 6 << "\" y=\"" << fmt("%.1f", y + 4)
      << "\" font-size=\"11\" text-anchor=\"end\">" << d << "</text>\n";
  }
}

void legend(std::ostream& o, const SkyChart& chart) {
  double x = kLeft, y = kTop + kHeight + 52;
  const auto entry = [&](const std::string& swatch, const std::string& label) {
    o << swatch << "<text x=\"" << x + 26 << "\" y=\"" << y + 4 << "\" font-size=\"12\">"
      << plot::xml_escape(label) << "</text>\n";
    x += 40 + 6.5 * static_cast<double>(label.size());
    if (x > kLeft + kWidth - 150) x = kLeft, y += 18;
  };
  for (std::size_t t = 0; t < chart.tracks.size(); ++t)
    entry("<line x1=\"" + fmt("%.1f", x) + "\" y1=\"" + fmt("%.1f", y) + "\" x2=\"" +
              fmt("%.1f", x + 20) + "\" y2=\"" + fmt("%.1f", y) + "\" stroke=\"" +
              kTrackColours[t % 8] + "\" stroke-width=\"2.5\"/>",
          chart.tracks[t].name + " boresight");
  entry("<circle cx=\"" + fmt("%.1f", x + 10) + "\" cy=\"" + fmt("%.1f", y) +
            "\" r=\"3.5\" fill=\"none\" stroke=\"#111\" stroke-width=\"1.5\"/>",
        "too few stars in the field there");
  entry("<line x1=\"" + fmt("%.1f", x) + "\" y1=\"" + fmt("%.1f", y) + "\" x2=\"" +
            fmt("%.1f", x + 20) + "\" y2=\"" + fmt("%.1f", y) +
            "\" stroke=\"#b197fc\" stroke-dasharray=\"5,3\" stroke-width=\"1.5\"/>",
        "galactic plane (the Milky Way)");
}

}  // namespace

std::string sky_chart_svg(const SkyChart& chart) {
  std::ostringstream o;
  const auto legend_rows = static_cast<double>(1 + (chart.tracks.size() + 2) / 4);
  const double height = kTop + kHeight + 52 + 18 * legend_rows + 10;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kLeft + kWidth + 30 << "\" height=\""
    << height << "\" viewBox=\"0 0 " << kLeft + kWidth + 30 << " " << height
    << "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << kLeft << "\" y=\"22\" font-size=\"16\" font-weight=\"bold\">"
    << plot::xml_escape(chart.title) << "</text>\n"
    << "<text x=\"" << kLeft << "\" y=\"42\" font-size=\"12\" fill=\"#444\">"
    << plot::xml_escape(chart.subtitle) << "</text>\n"
    << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << kWidth << "\" height=\""
    << kHeight << "\" fill=\"#0b1a33\"/>\n";
  grid(o);
  polyline(o, galactic_plane(),
           "fill=\"none\" stroke=\"#b197fc\" stroke-dasharray=\"5,3\" stroke-width=\"1.5\"");
  for (const CatalogueStar& s : chart.stars) {
    const double r = std::clamp(2.8 - 0.38 * s.vmag, 0.5, 3.2);
    o << "<circle cx=\"" << fmt("%.1f", px(s.ra_rad)) << "\" cy=\"" << fmt("%.1f", py(s.dec_rad))
      << "\" r=\"" << fmt("%.2f", r) << "\" fill=\"#f8f9fa\"/>\n";
  }
  for (std::size_t t = 0; t < chart.tracks.size(); ++t) {
    const SkyChart::Track& track = chart.tracks[t];
    const std::string style = std::string("fill=\"none\" stroke=\"") + kTrackColours[t % 8] +
                              "\" stroke-width=\"2\" stroke-opacity=\"0.9\"";
    polyline(o, track.points, style.c_str(), 5 * kDeg);
    for (const SkyChart::Point& p : track.points)  // the holds between retargets show too
      o << "<circle cx=\"" << fmt("%.1f", px(p.ra_rad)) << "\" cy=\"" << fmt("%.1f", py(p.dec_rad))
        << "\" r=\"1.3\" fill=\"" << kTrackColours[t % 8] << "\"/>\n";
    if (!track.star_test) continue;
    for (const SkyChart::Point& p : track.points)
      if (p.star_poor)
        o << "<circle cx=\"" << fmt("%.1f", px(p.ra_rad)) << "\" cy=\""
          << fmt("%.1f", py(p.dec_rad)) << "\" r=\"3.5\" fill=\"none\" stroke=\""
          << kTrackColours[t % 8] << "\" stroke-width=\"1.2\"/>\n";
  }
  o << "<text x=\"" << kLeft + kWidth / 2 << "\" y=\"" << kTop + kHeight + 30
    << "\" font-size=\"12\" text-anchor=\"middle\">right ascension (J2000, increasing to the "
       "left)</text>\n"
    << "<text transform=\"translate(20," << kTop + kHeight / 2
    << ") rotate(-90)\" font-size=\"12\" text-anchor=\"middle\">declination (deg)</text>\n";
  legend(o, chart);
  o << "</svg>\n";
  return o.str();
}

}  // namespace stplace
