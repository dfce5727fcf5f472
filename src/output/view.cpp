// `stplace view`: the page, its data as one JSON object, and three.js inlined.
#include "stplace/output/view.hpp"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/output/figures.hpp"
#include "stplace/output/plot.hpp"

#include "view_js.hpp"

namespace stplace {
namespace {

using nlohmann::json;

// Five decimals are enough to draw (1e-5 of a unit vector is 2 arcsec); half the bytes.
double rounded(double x) {
  return std::round(x * 1e5) / 1e5;
}

json flat(const std::vector<Vec3>& v) {
  json a = json::array();
  for (const Vec3& x : v)
    for (double c : {x.x, x.y, x.z}) a.push_back(rounded(c));
  return a;
}
json triple(Vec3 v) {
  return json::array({v.x, v.y, v.z});
}
json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(rounded(x));
  return a;
}

json data_json(const ViewData& d) {
  json j;
  j["modes"] = json::array();
  j["mode_colours"] = json::array();
  for (AttitudeMode m : {AttitudeMode::imaging, AttitudeMode::eclipse, AttitudeMode::sun_pointing,
                         AttitudeMode::nadir}) {
    j["modes"][static_cast<std::size_t>(m)] = std::string(mode_name(m));
    j["mode_colours"][static_cast<std::size_t>(m)] = mode_colour(m);
  }
  j["states"] = json::array();
  j["state_colours"] = json::array();
  for (int k = 0; k < kTrackerStates; ++k) {
    j["states"].push_back(state_name(k));
    j["state_colours"].push_back(state_colour(k));
  }
  j["size_m"] = d.size_m;
  j["body"] = numbers(d.body);
  j["parts"] = json::array();
  for (const ViewData::Part& p : d.parts)
    j["parts"].push_back({{"name", p.name},
                          {"triangles", numbers(p.triangles)},
                          {"axis", triple(p.axis)},
                          {"pivot", triple(p.pivot_m)}});
  j["trackers"] = json::array();
  for (const ViewData::Head& h : d.trackers)
    j["trackers"].push_back({{"name", h.name},
                             {"aperture", triple(h.aperture_m)},
                             {"boresight", triple(h.boresight)},
                             {"fov_half_rad", h.fov_half_rad},
                             {"clearance_half_rad", h.clearance_half_rad}});
  j["devices"] = json::array();
  for (const ViewData::Device& v : d.devices)
    j["devices"].push_back({{"name", v.name},
                            {"good", v.good},
                            {"bad", v.bad},
                            {"position", triple(v.position_m)},
                            {"axis", triple(v.axis)}});
  json s;
  s["t"] = d.t_s;
  s["mode"] = d.mode;
  s["eclipse"] = d.eclipse;
  s["sun"] = flat(d.sun);
  s["nadir"] = flat(d.nadir);
  s["moon"] = flat(d.moon);
  s["earth_rad"] = numbers(d.earth_rad);
  s["parts"] = json::array();
  for (const auto& a : d.part_angle_rad) s["parts"].push_back(numbers(a));
  s["states"] = d.states;
  s["devices"] = d.device_good;
  s["relays"] = json::array();
  for (const auto& r : d.relays) s["relays"].push_back(flat(r));
  j["steps"] = s;
  return j;
}

// The text of a <script> must not close it early.
std::string script_safe(std::string text) {
  for (std::size_t at = 0; (at = text.find("</script", at)) != std::string::npos; at += 2)
    text.replace(at, 2, "<\\/");
  return text;
}

}  // namespace

std::string view_html(const ViewData& data, const std::string& three_js,
                      const std::string& orbit_controls_js) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
    << plot::xml_escape(data.title) << "</title>\n<style>\n"
    << "body{margin:0;font-family:DejaVu Sans,Arial,sans-serif;font-size:13px;display:flex;"
       "height:100vh;background:#f4f5f7}\n"
       "#scene{flex:1;min-width:0;height:100%;display:block}\n"
       "#panel{width:360px;padding:12px;overflow:auto;box-sizing:border-box}\n"
       "h1{font-size:15px;margin:0 0 4px}p{margin:0 0 8px;color:#555}\n"
       "button{margin:2px;padding:3px 8px}input[type=range]{width:100%}\n"
       "#status{background:#fff;border:1px solid #ccc;padding:6px;white-space:pre}\n"
       "#strip{width:100%;height:auto;border:1px solid #ccc;cursor:pointer;"
       "image-rendering:pixelated}\n"
       "#legend span{display:inline-block;margin:2px 8px 2px 0}"
       "#legend i{display:inline-block;width:10px;height:10px;margin-right:4px}\n"
       "#summary{font-size:10px;color:#888;white-space:pre-wrap;word-break:break-all}\n"
       "</style></head><body>\n<canvas id=\"scene\"></canvas>\n<div id=\"panel\">\n<h1>"
    << plot::xml_escape(data.title) << "</h1>\n<p>" << plot::xml_escape(data.subtitle) << "</p>\n"
    << "<div><button id=\"play\">play</button> view: ";
  for (const char* v : {"+X", "-X", "+Y", "-Y", "+Z", "-Z"})
    o << "<button data-view=\"" << v << "\">" << v << "</button>";
  o << "<button data-view=\"reset\">reset</button></div>\n"
    << "<input id=\"slider\" type=\"range\" min=\"0\" value=\"0\">\n"
    << "<canvas id=\"strip\"></canvas>\n<div id=\"legend\"></div>\n"
    << "<pre id=\"status\"></pre>\n"
    << "<p>Drag to turn, scroll to zoom, right-drag to pan. Body axes: +Z_B nadir in nadir "
       "pointing. The Sun (yellow), the Earth (blue, its disc at its true angular size) and "
       "the Moon (grey) are drawn in their directions; each head's field of view is coloured "
       "by its state, its clearance cone in white wire.</p>\n"
    << "<pre id=\"summary\"></pre>\n</div>\n"
    << "<script type=\"application/json\" id=\"stplace-data\">"
    << script_safe(data_json(data).dump()) << "</script>\n"
    << "<script>" << script_safe(three_js) << "</script>\n"
    << "<script>" << script_safe(orbit_controls_js) << "</script>\n"
    << "<script>" << script_safe(kViewJs) << "</script>\n</body></html>\n";
  return o.str();
}

}  // namespace stplace
