#include "problem/devices.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "problem/readers.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/model/structure/structure.hpp"

namespace stplace {
namespace {

// The first name of each type is RAD1, ANT1, SA1, numbered within the type in file order.
std::string default_name(DeviceType type, std::size_t number) {
  const char* prefix = type == DeviceType::radiator        ? "RAD"
                       : type == DeviceType::relay_antenna ? "ANT"
                                                           : "SA";
  return prefix + std::to_string(number);
}

std::string type_list() {
  return "\"radiator\", \"relay_antenna\" or \"solar_panel\"";
}

// The keys only one type has, refused on the others with the type that takes them.
void refuse_foreign_keys(const ObjectReader& r, DeviceType type) {
  const std::pair<const char*, DeviceType> own[] = {
      {"sun_margin_deg", DeviceType::radiator},
      {"relay_longitudes_deg", DeviceType::relay_antenna},
      {"cone_half_angle_deg", DeviceType::relay_antenna},
      {"graze_km", DeviceType::relay_antenna},
      {"part", DeviceType::solar_panel}};
  for (const auto& [key, owner] : own)
    if (r.has(key) && owner != type)
      throw InputError(r.path_of(key), "applies to a " + std::string(device_type_name(owner)) +
                                           " only; this device is a " +
                                           std::string(device_type_name(type)));
}

// A device's keys about the structure (docs/model.md 20): `position_m` (its rays through
// it) and, for a solar panel, `part` (it turns with that part). True for a panel on a part,
// whose direction the part gives (resolve_device_parts): nothing more to read.
bool read_structure_keys(const ObjectReader& r, DeviceEntry& e) {
  if (const json* q = r.find("position_m")) {
    if (r.has("part"))
      throw InputError(r.path_of("position_m"),
                       "not with part: a panel on a part turns with it (the rays of a "
                       "device on the fixed body only)");
    e.position_m = read_position(*q, r.path_of("position_m"));
  }
  const json* part = r.find("part");
  if (!part) return false;
  e.part_name = as_string(*part, r.path_of("part"));
  for (const char* key : {"az_deg", "el_deg", "normal_body", "region", "fixed"})
    if (r.has(key))
      throw InputError(r.path_of(key),
                       "not with part: the panel's normal is the part's, "
                       "turned by its drive (spacecraft.parts[].normal_body)");
  e.fixed = true;  // the drive points it: nothing to search
  if (r.has("comment")) as_string(*r.find("comment"), r.path_of("comment"));
  return true;
}

DeviceEntry read_device(const json& value, const std::string& path,
                        std::vector<std::size_t>& numbered) {
  const ObjectReader r(value, path,
                       {"name", "type", "az_deg", "el_deg", "normal_body", "region", "fixed",
                        "sun_margin_deg", "relay_longitudes_deg", "cone_half_angle_deg", "graze_km",
                        "min_tracker_separation_deg", "part", "position_m", "comment"});
  DeviceEntry e;
  Device& d = e.device;
  const json& type = r.require("type");
  const std::optional<DeviceType> parsed =
      type.is_string() ? parse_device_type(type.get<std::string>()) : std::nullopt;
  if (!parsed)
    throw InputError(r.path_of("type"), "expected " + type_list() + ", got " + show(type));
  d.type = *parsed;
  d.name = r.string("name", default_name(d.type, ++numbered[static_cast<std::size_t>(d.type)]));
  if (d.name.empty()) throw InputError(r.path_of("name"), "must not be empty");
  if (d.name.find('.') != std::string::npos)
    throw InputError(r.path_of("name"),
                     "must not contain '.': objective terms are \"<device name>.<field>\", got " +
                         show(json(d.name)));
  refuse_foreign_keys(r, d.type);
  if (read_structure_keys(r, e)) return e;  // a panel on a part: its axis comes with it
  const std::optional<GivenDirection> axis = read_direction(r, "normal_body");
  const bool axis_given = axis.has_value();
  if (axis) {
    d.axis_B = axis->direction_B;
    e.given_as_vector = axis->as_vector;
  }
  e.fixed = r.boolean("fixed", false);
  if (const json* region = r.find("region")) e.region = read_region(*region, r.path_of("region"));
  if (!axis_given) {
    if (e.fixed)
      throw InputError(path,
                       "the mounting direction is missing: a fixed device needs az_deg and "
                       "el_deg, or normal_body");
    const AzElPoint start = e.region ? e.region->deepest_point_deg() : AzElPoint{0.0, 90.0};
    d.axis_B = boresight_from_az_el(start[0] * kDeg, start[1] * kDeg);
    e.axis_defaulted = true;
  }
  e.separation_given = r.has("min_tracker_separation_deg");
  e.min_tracker_separation_rad =
      r.number("min_tracker_separation_deg", 0, Range::closed(0, 180, "deg")) * kDeg;
  switch (d.type) {
    case DeviceType::radiator:
      d.sun_margin_rad = r.number("sun_margin_deg", 0, Range::half_open(0, 90, "deg")) * kDeg;
      break;
    case DeviceType::relay_antenna: {
      const json& lons = r.require("relay_longitudes_deg");
      const std::string at = r.path_of("relay_longitudes_deg");
      if (!lons.is_array() || lons.empty())
        throw InputError(at,
                         "expected a non-empty list of the relays' longitudes, deg east, such as "
                         "[-9.0, 31.0], got " +
                             show(lons));
      for (std::size_t i = 0; i < lons.size(); ++i)
        e.relay_longitudes_rad.push_back(
            as_number(lons[i], join_path(at, i), Range::closed(-180, 360, "deg")) * kDeg);
      d.cone_half_angle_rad =
          as_number(r.require("cone_half_angle_deg"), r.path_of("cone_half_angle_deg"),
                    Range{0.0, 180.0, true, false, "deg"}) *
          kDeg;
      e.graze_m = r.number("graze_km", 100, Range::half_open(0, 35786, "km")) * kKm;
      break;
    }
    case DeviceType::solar_panel:
      break;
  }
  if (r.has("comment")) as_string(*r.find("comment"), r.path_of("comment"));
  return e;
}

}  // namespace

void read_devices(const json* value, Problem& p) {
  p.devices.clear();
  p.flight.relays.clear();
  if (!value) return;
  if (!value->is_array())
    throw InputError("devices", "expected a list of devices, got " + show(*value));
  if (value->size() > kMaxTrackers)
    throw InputError("devices", "at most " + std::to_string(kMaxTrackers) + " devices, got " +
                                    std::to_string(value->size()));
  std::set<std::string> names;
  for (const TrackerEntry& t : p.trackers) names.insert(t.tracker.name);
  std::vector<std::size_t> numbered(3, 0);
  for (std::size_t i = 0; i < value->size(); ++i) {
    const std::string path = join_path("devices", i);
    DeviceEntry e = read_device((*value)[i], path, numbered);
    if (!names.insert(e.device.name).second)
      throw InputError(join_path(path, "name"),
                       "duplicate name " + show(json(e.device.name)) +
                           ": every device and tracker needs a name of its own");
    // Each distinct relay (longitude, grazing height) is one column of the history.
    for (double lon : e.relay_longitudes_rad) {
      const RelaySite site{lon, e.graze_m};
      auto at = std::find(p.flight.relays.begin(), p.flight.relays.end(), site);
      if (at == p.flight.relays.end()) at = p.flight.relays.insert(at, site);
      const auto column = static_cast<std::size_t>(at - p.flight.relays.begin());
      if (std::find(e.device.relays.begin(), e.device.relays.end(), column) ==
          e.device.relays.end())
        e.device.relays.push_back(column);
    }
    p.devices.push_back(std::move(e));
  }
}

std::optional<ObjectiveTerm> read_device_term(const std::string& key, double weight,
                                              const Problem& p, const std::string& path) {
  const std::size_t dot = key.find('.');
  if (dot == std::string::npos) return std::nullopt;
  const std::string name = key.substr(0, dot), field = key.substr(dot + 1);
  std::vector<std::string> names;
  for (const DeviceEntry& e : p.devices) names.push_back(e.device.name);
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) {
    const std::string near = closest_name(name, names);
    throw InputError(path, "no device named \"" + name + "\"" +
                               (names.empty()  ? std::string("; the problem has no devices")
                                : near.empty() ? ""
                                               : "; did you mean " + near + "?"));
  }
  const auto index = static_cast<std::size_t>(found - names.begin());
  const Device& d = p.devices[index].device;
  const std::optional<DeviceField> f = parse_device_field(d.type, field);
  if (!f) {
    std::string fields;
    for (DeviceField g : device_fields(d.type))
      fields += (fields.empty() ? "" : ", ") + std::string(device_field_name(g));
    throw InputError(path, "a " + std::string(device_type_name(d.type)) + " has no field \"" +
                               field + "\"; expected " + fields);
  }
  ObjectiveTerm term{ObjectiveTerm::Kind::device, 0, weight};
  term.device = index;
  term.field = *f;
  term.device_name = d.name;
  return term;
}

void read_device_requirements(const ObjectReader& r, Problem& p) {
  for (const char* key : {"device_min", "device_max"}) {
    const json* value = r.find(key);
    if (!value) continue;
    const std::string path = r.path_of(key);
    if (!value->is_object())
      throw InputError(path,
                       "expected an object from \"<device>.<field>\" to its bound, such as "
                       "{\"RAD1.sun_free\": 0.9}, got " +
                           show(*value));
    for (const auto& item : value->items()) {
      const std::string at = join_path(path, item.key());
      std::optional<ObjectiveTerm> term = read_device_term(item.key(), 0.0, p, at);
      if (!term)
        throw InputError(at, "the key is \"<device name>.<field>\", such as RAD1.sun_free");
      const bool seconds = term->field == DeviceField::longest_gap_s;
      const bool count = term->field == DeviceField::contacts_per_orbit;
      const Range range = seconds ? Range::at_least(0, "s")
                          : count ? Range::at_least(0, "per orbit")
                                  : Range::closed(0, 1, "");
      Requirement q{*term, as_number(item.value(), at, range)};
      q.maximum = std::string(key) == "device_max";
      p.requirements.push_back(q);
    }
  }
}

namespace {

// A device's ray from its position through the spacecraft's structure (docs/model.md 20):
// the fixed mesh, and each part turned to the step's drive angle (the ray turned back into
// the part's frame at angle 0 instead).
class DeviceRays final : public RayTest {
 public:
  DeviceRays(const Spacecraft& sc, const std::vector<PartDrive>& drives, Vec3 position_m)
      : body_(sc.structure), position_(position_m), drives_(drives) {
    for (const SpacecraftPart& part : sc.parts) parts_.push_back({part.structure, part.pivot_m});
  }
  bool blocked(Vec3 d, const std::vector<double>& angles) const override {
    if (body_ && body_->ray_meets(position_, d, kOwnMountDistance_m)) return true;
    for (std::size_t k = 0; k < parts_.size(); ++k) {
      const Vec3 a = drives_[k].axis_B, pivot = parts_[k].second;
      const double back = -angles.at(k);
      const Vec3 origin = pivot + rotate_about(position_ - pivot, a, back);
      if (parts_[k].first->ray_meets(origin, rotate_about(d, a, back), kOwnMountDistance_m))
        return true;
    }
    return false;
  }

 private:
  std::shared_ptr<const Structure> body_;
  Vec3 position_;
  std::vector<PartDrive> drives_;
  std::vector<std::pair<std::shared_ptr<const Structure>, Vec3>> parts_;
};

// devices[i].position_m: the device's rays to the Sun (a radiator, a fixed panel) or to each
// of its relays become rays of the flight.
void watch_rays(Problem& p, std::size_t i) {
  DeviceEntry& e = p.devices[i];
  if (!e.position_m) return;
  if (!p.spacecraft)
    throw InputError(join_path(join_path("devices", i), "position_m"),
                     "needs spacecraft.mesh or spacecraft.parts: the rays are tested against "
                     "the structure");
  const auto test =
      std::make_shared<const DeviceRays>(*p.spacecraft, p.flight.parts, *e.position_m);
  e.ray_test = test;
  Device& d = e.device;
  if (d.type == DeviceType::relay_antenna) {
    for (std::size_t relay : d.relays) {
      d.relay_rays.push_back(static_cast<int>(p.flight.rays.size()));
      p.flight.rays.push_back({test, static_cast<int>(relay)});
    }
  } else {
    d.sun_ray = static_cast<int>(p.flight.rays.size());
    p.flight.rays.push_back({test, -1});
  }
}

}  // namespace

void resolve_device_parts(Problem& p) {
  for (std::size_t i = 0; i < p.devices.size(); ++i) {
    watch_rays(p, i);
    DeviceEntry& e = p.devices[i];
    if (e.part_name.empty()) continue;
    const std::string at = join_path(join_path("devices", i), "part");
    std::vector<std::string> names;
    for (const PartDrive& d : p.flight.parts) names.push_back(d.name);
    const auto found = std::find(names.begin(), names.end(), e.part_name);
    if (found == names.end())
      throw InputError(at, "no part named " + show(json(e.part_name)) +
                               (names.empty() ? std::string("; the problem has no spacecraft.parts")
                                              : "; the parts are " + show(json(names))));
    e.device.part = static_cast<std::size_t>(found - names.begin());
    e.device.on_part = p.flight.parts[e.device.part];
    e.device.axis_B = e.device.on_part->normal0_B;  // at drive angle 0
    e.given_as_vector = true;
  }
}

json devices_resolved_json(const Problem& p) {
  json out = json::array();
  for (const DeviceEntry& e : p.devices) {
    const Device& d = e.device;
    json j = {
        {"name", d.name}, {"type", std::string(device_type_name(d.type))}, {"fixed", e.fixed}};
    if (!e.part_name.empty()) {  // docs/model.md 20: its normal is the part's
      j.erase("fixed");
      j["part"] = e.part_name;
      out.push_back(j);
      continue;
    }
    if (e.given_as_vector) {
      j["normal_body"] = {d.axis_B.x, d.axis_B.y, d.axis_B.z};
    } else {
      double az, el;
      az_el_from_boresight(d.axis_B, az, el);
      j["az_deg"] = az / kDeg;
      j["el_deg"] = el / kDeg;
    }
    if (e.min_tracker_separation_rad > 0)
      j["min_tracker_separation_deg"] = e.min_tracker_separation_rad / kDeg;
    if (e.position_m) j["position_m"] = {e.position_m->x, e.position_m->y, e.position_m->z};
    switch (d.type) {
      case DeviceType::radiator:
        j["sun_margin_deg"] = d.sun_margin_rad / kDeg;
        break;
      case DeviceType::relay_antenna: {
        json lons = json::array();
        for (double lon : e.relay_longitudes_rad) lons.push_back(lon / kDeg);
        j["relay_longitudes_deg"] = lons;
        j["cone_half_angle_deg"] = d.cone_half_angle_rad / kDeg;
        j["graze_km"] = e.graze_m / kKm;
        break;
      }
      case DeviceType::solar_panel:
        break;
    }
    if (e.region) {
      json polygons = json::array();
      for (const PolygonWithHoles& poly : e.region->polygons())
        polygons.push_back({{"outer", poly.outer}, {"holes", poly.holes}});
      j["region"] = polygons;
    }
    out.push_back(j);
  }
  return out;
}

std::vector<std::string> device_warnings(const Problem& p) {
  std::vector<std::string> out;
  const double perigee_m =
      p.flight.elements.semi_major_axis_m * (1.0 - p.flight.elements.eccentricity) -
      p.flight.constants.earth_radius_m;
  for (std::size_t i = 0; i < p.devices.size(); ++i) {
    const DeviceEntry& e = p.devices[i];
    const std::string path = join_path("devices", i);
    if (e.device.type == DeviceType::relay_antenna && e.graze_m >= perigee_m)
      out.push_back(join_path(path, "graze_km") + ": the grazing height (" +
                    std::to_string(e.graze_m / kKm) +
                    " km) is not below the perigee altitude: the line of sight starts inside "
                    "it, so the antenna is never linked at perigee");
    if (e.fixed && e.region) {
      double az, el;
      az_el_from_boresight(e.device.axis_B, az, el);
      const double outside = e.region->signed_distance_deg(az / kDeg, el / kDeg);
      if (outside > 1e-9)
        out.push_back(join_path(path, "fixed") + ": the device is fixed " +
                      std::to_string(outside) +
                      " deg outside its own region (az/el plane); optimize keeps it there");
    }
  }
  return out;
}

}  // namespace stplace
