#include "stplace/output/device_report.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "output/format.hpp"
#include "stplace/model/sensors/tracker.hpp"

namespace stplace {

using nlohmann::json;

namespace {

using format::fixed;
using format::kModes;
using format::number_or_null;

std::string plus_minus(const Estimate& e, int digits) {
  return fixed(e.mean, digits) + " +- " + fixed(e.se, digits);
}

void add_estimate(json& j, const std::string& key, const Estimate& e) {
  j[key] = number_or_null(e.mean);
  j[key + "_se"] = number_or_null(e.se);
}

json relay_longitudes_json(const DeviceEntry& e) {
  json lons = json::array();
  for (double lon : e.relay_longitudes_rad) lons.push_back(lon / kDeg);
  return lons;
}

}  // namespace

double nearest_tracker_rad(const Problem& p, const Device& device) {
  double nearest = kPi;
  for (const TrackerEntry& t : p.trackers)
    nearest = std::min(nearest, angle_between(device.axis_B, t.tracker.boresight_B));
  return nearest;
}

json devices_json(const Problem& p) {
  json out = json::array();
  for (const DeviceEntry& e : p.devices) {
    const Device& d = e.device;
    json j = {{"name", d.name},
              {"type", std::string(device_type_name(d.type))},
              {"fixed", e.fixed},
              {"nearest_tracker_deg", nearest_tracker_rad(p, d) / kDeg}};
    format::put_direction(j, d.axis_B, "normal_body");
    if (e.min_tracker_separation_rad > 0)
      j["min_tracker_separation_deg"] = e.min_tracker_separation_rad / kDeg;
    if (d.type == DeviceType::radiator) j["sun_margin_deg"] = d.sun_margin_rad / kDeg;
    if (d.type == DeviceType::relay_antenna) {
      j["relay_longitudes_deg"] = relay_longitudes_json(e);
      j["cone_half_angle_deg"] = d.cone_half_angle_rad / kDeg;
      j["graze_km"] = e.graze_m / kKm;
    }
    tidy_numbers(j);  // 30 deg through radians and back is written 30
    out.push_back(j);
  }
  return out;
}

json devices_evaluation_json(const Problem& p, const Evaluation& ev) {
  json out = devices_json(p);
  for (std::size_t i = 0; i < ev.devices.size() && i < out.size(); ++i) {
    const Evaluation::PerDevice& m = ev.devices[i];
    json& j = out[i];
    switch (p.devices[i].device.type) {
      case DeviceType::radiator:
        add_estimate(j, "sun_free", m.sun_free);
        add_estimate(j, "earth_view_factor", m.earth_view_factor);
        break;
      case DeviceType::relay_antenna:
        add_estimate(j, "linked", m.linked);
        add_estimate(j, "contacts_per_orbit", m.contacts_per_orbit);
        j["contact_time_per_orbit_s"] = number_or_null(m.contact_time_per_orbit_s);
        j["longest_gap_s"] = m.longest_gap_s;
        break;
      case DeviceType::solar_panel: {
        add_estimate(j, "power_factor", m.power_factor);
        j["power_factor_sunlit"] = number_or_null(m.power_factor_sunlit);
        json by_mode = json::object();
        for (AttitudeMode mode : kModes) {
          const double v = m.power_factor_by_mode[static_cast<std::size_t>(mode)];
          if (std::isfinite(v)) by_mode[std::string(mode_name(mode))] = v;
        }
        j["power_factor_by_mode"] = by_mode;
        break;
      }
    }
  }
  return out;
}

std::string devices_evaluation_text(const Problem& p, const Evaluation& ev) {
  std::ostringstream o;
  char line[320];
  std::snprintf(line, sizeof line, "%-10s %-13s %8s %8s %9s  %s\n", "device", "type", "az_deg",
                "el_deg", "tracker_deg", "measures (means over replications +- standard error)");
  o << line;
  for (std::size_t i = 0; i < ev.devices.size() && i < p.devices.size(); ++i) {
    const Device& d = p.devices[i].device;
    const Evaluation::PerDevice& m = ev.devices[i];
    double az, el;
    az_el_from_boresight(d.axis_B, az, el);
    std::string measures;
    switch (d.type) {
      case DeviceType::radiator:
        measures = "Sun-free " + plus_minus(m.sun_free, 4) + ", Earth view factor " +
                   plus_minus(m.earth_view_factor, 4);
        break;
      case DeviceType::relay_antenna:
        measures = "linked " + plus_minus(m.linked, 4) + " (" +
                   fixed(m.contact_time_per_orbit_s / 60.0, 1) + " min an orbit), " +
                   plus_minus(m.contacts_per_orbit, 2) + " contacts an orbit, longest gap " +
                   fixed(m.longest_gap_s, 0) + " s";
        break;
      case DeviceType::solar_panel: {
        measures = "power factor " + plus_minus(m.power_factor, 4) + " (sunlit " +
                   fixed(m.power_factor_sunlit, 4) + ";";
        for (AttitudeMode mode : kModes) {
          const double v = m.power_factor_by_mode[static_cast<std::size_t>(mode)];
          if (!std::isfinite(v)) continue;
          measures += ' ';
          measures += mode_name(mode);
          measures += ' ';
          measures += fixed(v, 3);
        }
        measures += ")";
        break;
      }
    }
    std::snprintf(line, sizeof line, "%-10s %-13s %8.2f %8.2f %9.1f   %s\n", d.name.c_str(),
                  std::string(device_type_name(d.type)).c_str(), az / kDeg, el / kDeg,
                  nearest_tracker_rad(p, d) / kDeg, measures.c_str());
    o << line;
  }
  return o.str();
}

std::string devices_text(const Problem& p) {
  std::ostringstream o;
  for (const DeviceEntry& e : p.devices) {
    const Device& d = e.device;
    double az, el;
    az_el_from_boresight(d.axis_B, az, el);
    o << "  " << d.name << " (" << device_type_name(d.type) << ") at az " << fixed(az / kDeg, 2)
      << ", el " << fixed(el / kDeg, 2) << " deg" << (e.fixed ? ", fixed" : "");
    switch (d.type) {
      case DeviceType::radiator:
        o << "; Sun-free beyond " << fixed(90 + d.sun_margin_rad / kDeg, 1)
          << " deg from its normal";
        break;
      case DeviceType::relay_antenna: {
        o << "; relays at";
        for (double lon : e.relay_longitudes_rad) o << " " << fixed(lon / kDeg, 1);
        o << " deg east, steering cone " << fixed(d.cone_half_angle_rad / kDeg, 1)
          << " deg, line of sight above " << fixed(e.graze_m / kKm, 0) << " km";
        break;
      }
      case DeviceType::solar_panel:
        o << "; body-fixed";
        break;
    }
    if (e.min_tracker_separation_rad > 0)
      o << "; at least " << fixed(e.min_tracker_separation_rad / kDeg, 1)
        << " deg from every tracker";
    if (e.region) o << "; region " << fixed(e.region->solid_angle_deg2(), 0) << " deg^2";
    o << "\n";
  }
  return o.str();
}

std::vector<std::string> device_timeline_columns(const Problem& p) {
  std::vector<std::string> out;
  for (const DeviceEntry& e : p.devices) {
    const std::string& n = e.device.name;
    switch (e.device.type) {
      case DeviceType::radiator:
        out.push_back(n + "_sun_free");
        out.push_back(n + "_view_factor");
        break;
      case DeviceType::relay_antenna:
        out.push_back(n + "_linked");
        break;
      case DeviceType::solar_panel:
        out.push_back(n + "_power");
        break;
    }
  }
  return out;
}

std::vector<double> device_timeline_values(const Problem& p, const std::vector<DeviceStep>& steps) {
  std::vector<double> out;
  for (std::size_t d = 0; d < p.devices.size(); ++d) {
    const DeviceStep& st = steps[d];
    switch (p.devices[d].device.type) {
      case DeviceType::radiator:
        out.push_back(st.good ? 1 : 0);
        out.push_back(st.value);
        break;
      case DeviceType::relay_antenna:
        out.push_back(st.good ? 1 : 0);
        break;
      case DeviceType::solar_panel:
        out.push_back(st.value);
        break;
    }
  }
  return out;
}

}  // namespace stplace
