#pragma once
// The sky the star test counts (docs/model.md 21): the catalogue's stars to the limit in
// right ascension and declination (J2000), the galactic plane, and each head's boresight
// track over the first orbit, its star-poor steps marked (`draw --sky`, the report).
#include <string>
#include <vector>

#include "stplace/model/environment/stars.hpp"

namespace stplace {

struct SkyChart {
  std::string title, subtitle;
  std::vector<CatalogueStar> stars;  ///< drawn, brighter ones larger
  struct Point {
    double ra_rad = 0, dec_rad = 0;  ///< the boresight, J2000
    bool star_poor = false;          ///< fewer than min_stars stars in the field
  };
  struct Track {
    std::string name;
    double half_angle_rad = 0;  ///< its field, drawn round the first point
    std::vector<Point> points;  ///< in step order
    bool star_test = false;     ///< star_poor means something
  };
  std::vector<Track> tracks;
};

/// The chart as a self-contained SVG: right ascension increasing to the left (as the sky
/// is seen from inside), 0 to 24 h, declination -90 to 90 deg.
std::string sky_chart_svg(const SkyChart& chart);

}  // namespace stplace
