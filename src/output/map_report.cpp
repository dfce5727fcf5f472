#include "stplace/output/map_report.hpp"

#include <charconv>
#include <sstream>

#include <nlohmann/json.hpp>

namespace stplace {
namespace {

std::string shortest(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

}  // namespace

std::string sky_map_csv(const SkyMap& map, bool moon) {
  std::ostringstream csv;
  csv << "az_deg,el_deg,t_rel,sun_blinded,earth_blocked" << (moon ? ",moon_blinded" : "")
      << (map.stars.empty() ? "" : ",stars") << (map.gain.empty() ? "" : ",gain")
      << (map.obstructed.empty() ? "" : ",obstructed") << "\n";
  for (std::size_t i = 0; i < map.az_deg.size(); ++i)
    for (std::size_t j = 0; j < map.el_deg.size(); ++j) {
      csv << shortest(map.az_deg[i]) << ',' << shortest(map.el_deg[j]) << ','
          << shortest(map.at(map.t_rel, i, j)) << ',' << shortest(map.at(map.sun_blinded, i, j))
          << ',' << shortest(map.at(map.earth_blocked, i, j));
      if (moon) csv << ',' << shortest(map.at(map.moon_blinded, i, j));
      if (!map.stars.empty()) csv << ',' << shortest(map.at(map.stars, i, j));
      if (!map.gain.empty()) csv << ',' << shortest(map.at(map.gain, i, j));
      if (!map.obstructed.empty())
        csv << ',' << static_cast<int>(map.obstructed[i * map.el_deg.size() + j]);
      csv << '\n';
    }
  return csv.str();
}

nlohmann::json sky_map_json(const SkyMap& map, const std::string& tracker_name, bool moon) {
  nlohmann::json j = {{"tracker", tracker_name},
                      {"az_deg", map.az_deg},
                      {"el_deg", map.el_deg},
                      {"t_rel", map.t_rel},
                      {"sun_blinded", map.sun_blinded},
                      {"earth_blocked", map.earth_blocked},
                      {"steps", map.steps},
                      {"replications", map.replications},
                      {"layout", "index = i_az * len(el_deg) + i_el"}};
  if (moon) j["moon_blinded"] = map.moon_blinded;
  if (!map.stars.empty()) j["stars"] = map.stars;  // docs/model.md 21
  if (!map.obstructed.empty()) {
    std::vector<int> flags(map.obstructed.begin(), map.obstructed.end());
    j["obstructed"] = flags;
  }
  if (!map.gain.empty()) {
    j["gain"] = map.gain;
    j["gain_term"] = map.gain_term;
    j["gain_baseline"] = map.gain_baseline;
  }
  return j;
}

std::string device_map_csv(const DeviceSkyMap& map) {
  std::ostringstream csv;
  csv << "az_deg,el_deg";
  for (DeviceField f : map.fields) csv << ',' << device_field_name(f);
  csv << (map.obstructed.empty() ? "" : ",obstructed") << '\n';
  const std::size_t n_el = map.el_deg.size();
  for (std::size_t i = 0; i < map.az_deg.size(); ++i)
    for (std::size_t j = 0; j < n_el; ++j) {
      csv << shortest(map.az_deg[i]) << ',' << shortest(map.el_deg[j]);
      for (const std::vector<double>& layer : map.layers)
        csv << ',' << shortest(layer[i * n_el + j]);
      if (!map.obstructed.empty()) csv << ',' << static_cast<int>(map.obstructed[i * n_el + j]);
      csv << '\n';
    }
  return csv.str();
}

nlohmann::json device_map_json(const DeviceSkyMap& map, const Device& device) {
  nlohmann::json j = {{"device", device.name},
                      {"type", std::string(device_type_name(device.type))},
                      {"az_deg", map.az_deg},
                      {"el_deg", map.el_deg},
                      {"steps", map.steps},
                      {"replications", map.replications},
                      {"layout", "index = i_az * len(el_deg) + i_el"}};
  for (std::size_t i = 0; i < map.fields.size(); ++i)
    j[std::string(device_field_name(map.fields[i]))] = map.layers[i];
  if (!map.obstructed.empty())
    j["obstructed"] = std::vector<int>(map.obstructed.begin(), map.obstructed.end());
  return j;
}

std::vector<double> default_map_levels(const std::string& what) {
  if (what == "gain" || what == "moon") return {};
  // A device's fields (docs/model.md 17), each on its own scale.
  if (what == "sun_free") return {0.9, 0.95, 0.99};
  if (what == "earth_view_factor") return {0.1, 0.2, 0.3};
  if (what == "power_factor") return {0.2, 0.4, 0.6};
  if (what == "linked" || what == "contacts_per_orbit" || what == "longest_gap_s") return {};
  return {0.5, 0.8, 0.9};
}

}  // namespace stplace
