#pragma once
// The interactive 3-D view of a flight (`stplace view`, docs/view.md): one self-contained
// HTML page, three.js inlined, that draws the spacecraft, each head's cones coloured by its
// state, and the Sun, the Earth and the Moon in body axes, step after step. Every number it
// shows comes from the program; the page only draws them.
#include <string>
#include <vector>

#include "stplace/model/vec3.hpp"

namespace stplace {

struct ViewData {
  std::string title, subtitle;
  double size_m = 1;         ///< the structure's radius about the body origin (the scale)
  std::vector<double> body;  ///< the fixed mesh's triangles, x y z after x y z, m, body axes
  struct Part {
    std::string name;
    std::vector<double> triangles;  ///< at drive angle 0
    Vec3 axis, pivot_m;
  };
  std::vector<Part> parts;
  struct Head {
    std::string name;
    Vec3 aperture_m, boresight;
    double fov_half_rad = 0, clearance_half_rad = 0;
  };
  std::vector<Head> trackers;
  struct Device {
    std::string name, good, bad;  ///< what its flag means either way ("Sun-free", "Sun on it")
    Vec3 position_m, axis;
  };
  std::vector<Device> devices;
  // The steps, in order.
  std::vector<double> t_s;
  std::vector<int> mode, eclipse;      ///< AttitudeMode's value; 1 in the umbra
  std::vector<Vec3> sun, nadir, moon;  ///< unit, body axes (the Moon 0 where it cannot blind)
  std::vector<double> earth_rad;       ///< the Earth disc's angular radius, rad
  std::vector<std::vector<double>> part_angle_rad;  ///< [part][step]
  /// [head][step]: tracker_state's code (stplace/output/figures.hpp).
  std::vector<std::vector<int>> states;
  std::vector<std::vector<int>> device_good;  ///< [device][step]
  /// [relay][step]: each relay's unit direction in body axes, 0 where the Earth hides it.
  std::vector<std::vector<Vec3>> relays;
};

/// The page: `three_js` and `orbit_controls_js` are the library's texts, inlined.
std::string view_html(const ViewData& data, const std::string& three_js,
                      const std::string& orbit_controls_js);

}  // namespace stplace
