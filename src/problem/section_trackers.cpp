// The problem file's `trackers` list (docs/problem-files.md): each tracker read, written back and
// warned about; the trackers as flown.
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "problem/readers.hpp"
#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

namespace {

// The datasheet's further exclusions (docs/model.md sections 11 and 12): the dark Earth
// limb's extra, and the Moon's half-angle with the least illumination that blinds.
void read_datasheet_exclusions(const ObjectReader& r, Tracker& t) {
  if (const auto x = r.optional_number("earth_dark_exclusion_deg", Range::half_open(0, 90, "deg")))
    t.earth_dark_exclusion_rad = *x * kDeg;
  if (const auto q = r.optional_number("moon_exclusion_deg", Range::open(0, 90, "deg")))
    t.moon_exclusion_rad = *q * kDeg;
  if (r.has("moon_min_illumination") && !t.moon_exclusion_rad)
    throw InputError(r.path_of("moon_min_illumination"),
                     "needs moon_exclusion_deg: without it the tracker has no Moon test");
  t.moon_min_illumination = r.number("moon_min_illumination", 0, Range::closed(0, 1, ""));
  // The rate limit and the re-acquisition time (docs/model.md 14).
  if (const auto w = r.optional_number("max_rate_deg_s", Range::above(0, "deg/s")))
    t.max_rate_rad_s = *w * kDeg;
  t.reacquisition_s = r.number("reacquisition_s", 0, Range::at_least(0, "s"));
  // The measurement noise (docs/model.md 15), 1 sigma: both or neither.
  const bool cross = r.has("noise_cross_arcsec"), roll = r.has("noise_roll_arcsec");
  if (cross != roll)
    throw InputError(r.path_of(cross ? "noise_roll_arcsec" : "noise_cross_arcsec"),
                     "missing: a tracker's noise needs both noise_cross_arcsec (across the "
                     "boresight) and noise_roll_arcsec (about it), 1 sigma");
  if (cross)
    t.noise = TrackerNoise{r.number("noise_cross_arcsec", 0, Range::above(0, "arcsec")) * kArcsec,
                           r.number("noise_roll_arcsec", 0, Range::above(0, "arcsec")) * kArcsec};
}

// A tracker's keys (docs/problem-files.md, "Trackers").
const std::vector<std::string> kTrackerKeys = {"name",
                                               "az_deg",
                                               "el_deg",
                                               "boresight_body",
                                               "fov_deg",
                                               "sun_margin_deg",
                                               "earth_margin_deg",
                                               "sun_exclusion_deg",
                                               "earth_exclusion_deg",
                                               "atmosphere_km",
                                               "earth_dark_exclusion_deg",
                                               "moon_exclusion_deg",
                                               "moon_min_illumination",
                                               "max_rate_deg_s",
                                               "reacquisition_s",
                                               "noise_cross_arcsec",
                                               "noise_roll_arcsec",
                                               "position_m",
                                               "structure_clearance_deg",
                                               "min_stars",
                                               "star_magnitude_limit",
                                               "region",
                                               "fixed",
                                               "comment"};

// The star test's keys (docs/model.md 21), both or neither; its field comes with the
// catalogue (read_stars).
void read_star_test(const ObjectReader& r, Tracker& t) {
  const bool count = r.has("min_stars"), limit = r.has("star_magnitude_limit");
  if (count != limit)
    throw InputError(r.path_of(count ? "star_magnitude_limit" : "min_stars"),
                     std::string("missing: the star test needs both min_stars (the stars it must "
                                 "see, a whole number >= 1) and star_magnitude_limit (the "
                                 "faintest it detects, V in [-2, 12]); ") +
                         (count ? "min_stars" : "star_magnitude_limit") + " is given");
  if (!count) return;
  StarTest test;
  test.min_stars = static_cast<int>(r.integer("min_stars", 1, 1, 10000));
  test.magnitude_limit = r.number("star_magnitude_limit", 6, Range::closed(-2, 12, "V"));
  t.stars = test;
}

// The boresight as az_deg/el_deg or as boresight_body (not both); returns whether one is given.
bool read_boresight(const ObjectReader& r, TrackerEntry& e) {
  const std::optional<GivenDirection> d = read_direction(r, "boresight_body");
  if (!d) return false;
  e.tracker.boresight_B = d->direction_B;
  e.given_as_vector = d->as_vector;
  return true;
}

// The Sun exclusion and the lit limb's extra angle: given, or from the field of view and a
// margin, (fov + margin) / 2.
void read_exclusions(const ObjectReader& r, const std::string& path, double fov, Tracker& t) {
  if (const auto s = r.optional_number("sun_exclusion_deg", Range::open(0, 90, "deg"))) {
    t.sun_exclusion_rad = *s * kDeg;
  } else {
    const double margin = r.number("sun_margin_deg", 50, Range::at_least(0, "deg"));
    const double half = 0.5 * (fov + margin);
    if (!(half > 0 && half < 90))
      throw InputError(
          path, "the Sun half-angle (fov_deg + sun_margin_deg)/2 must be in (0, 90) deg, got " +
                    show(json(half)));
    t.sun_exclusion_rad = half * kDeg;
  }
  if (const auto x = r.optional_number("earth_exclusion_deg", Range::half_open(0, 90, "deg"))) {
    t.earth_exclusion_rad = *x * kDeg;
  } else {
    const double margin = r.number("earth_margin_deg", 20, Range::at_least(0, "deg"));
    const double extra = 0.5 * (fov + margin);
    if (!(extra >= 0 && extra < 90))
      throw InputError(
          path,
          "the Earth extra angle (fov_deg + earth_margin_deg)/2 must be in [0, 90) deg, got " +
              show(json(extra)));
    t.earth_exclusion_rad = extra * kDeg;
  }
}

// A tracker to be placed may come without a boresight: it starts deepest inside its region
// (or at the zenith, -z_B, without a region), and load_problem notes where.
void default_boresight(const std::string& path, TrackerEntry& e) {
  if (e.fixed)
    throw InputError(path,
                     "the boresight is missing: a fixed tracker needs az_deg and el_deg, or "
                     "boresight_body");
  const AzElPoint start = e.region ? e.region->deepest_point_deg() : AzElPoint{0.0, 90.0};
  e.tracker.boresight_B = boresight_from_az_el(start[0] * kDeg, start[1] * kDeg);
  e.boresight_defaulted = true;
}

TrackerEntry read_tracker(const json& value, const std::string& path, std::size_t index) {
  const ObjectReader r(value, path, kTrackerKeys);
  TrackerEntry e;
  Tracker& t = e.tracker;
  t.name = r.string("name", "ST" + std::to_string(index + 1));
  if (t.name.empty()) throw InputError(r.path_of("name"), "must not be empty");
  const bool boresight_given = read_boresight(r, e);
  r.exclusive("sun_margin_deg", "sun_exclusion_deg");
  r.exclusive("earth_margin_deg", "earth_exclusion_deg");
  const double fov = r.number("fov_deg", 20, Range::half_open(0, 180, "deg"));
  e.fov_rad = fov * kDeg;
  read_exclusions(r, path, fov, t);
  t.atmosphere_m = r.number("atmosphere_km", 0, Range::closed(0, 1000, "km")) * kKm;
  read_datasheet_exclusions(r, t);
  read_star_test(r, t);
  if (const json* v = r.find("position_m"))
    e.position_m = read_position(*v, r.path_of("position_m"));
  e.clearance_rad =
      r.number("structure_clearance_deg", fov / 2, Range{0.0, 90.0, true, false, "deg"}) * kDeg;
  e.fixed = r.boolean("fixed", false);
  if (const json* region = r.find("region")) e.region = read_region(*region, r.path_of("region"));
  if (!boresight_given) default_boresight(path, e);
  if (r.has("comment")) as_string(*r.find("comment"), r.path_of("comment"));
  return e;
}

}  // namespace

void read_trackers(const json* value, Problem& p) {
  if (!value) throw InputError("trackers", "required key is missing");
  if (!value->is_array() || value->empty())
    throw InputError("trackers", "expected a non-empty list of trackers, got " + show(*value));
  if (value->size() > kMaxTrackers)
    throw InputError("trackers", "at most " + std::to_string(kMaxTrackers) + " trackers, got " +
                                     std::to_string(value->size()));
  std::set<std::string> names;
  for (std::size_t i = 0; i < value->size(); ++i) {
    TrackerEntry e = read_tracker((*value)[i], join_path("trackers", i), i);
    if (!names.insert(e.tracker.name).second)
      throw InputError(join_path(join_path("trackers", i), "name"),
                       "duplicate tracker name " + show(json(e.tracker.name)));
    p.trackers.push_back(std::move(e));
  }
  // The history holds the Moon when some tracker tests it (docs/model.md 11); below the least
  // of their minimum illuminations it can blind none of them.
  MoonSetup& moon = p.flight.moon;
  moon = {};
  for (const TrackerEntry& e : p.trackers) {
    if (!e.tracker.moon_exclusion_rad) continue;
    moon.min_illumination = moon.enabled
                                ? std::min(moon.min_illumination, e.tracker.moon_min_illumination)
                                : e.tracker.moon_min_illumination;
    moon.enabled = true;
  }
  // The body rate in the history when some tracker has a rate limit (docs/model.md 14).
  p.flight.body_rate = false;
  for (const TrackerEntry& e : p.trackers)
    p.flight.body_rate = p.flight.body_rate || e.tracker.max_rate_rad_s.has_value();
}

void write_trackers(const Problem& p, json& j) {
  j["trackers"] = json::array();
  for (const TrackerEntry& e : p.trackers) {
    double az, el_rad;
    az_el_from_boresight(e.tracker.boresight_B, az, el_rad);
    json t = {{"name", e.tracker.name},
              {"fov_deg", e.fov_rad / kDeg},
              {"sun_exclusion_deg", e.tracker.sun_exclusion_rad / kDeg},
              {"earth_exclusion_deg", e.tracker.earth_exclusion_rad / kDeg},
              {"atmosphere_km", e.tracker.atmosphere_m / kKm},
              {"fixed", e.fixed}};
    if (e.tracker.earth_dark_exclusion_rad)
      t["earth_dark_exclusion_deg"] = *e.tracker.earth_dark_exclusion_rad / kDeg;
    if (e.tracker.moon_exclusion_rad) {
      t["moon_exclusion_deg"] = *e.tracker.moon_exclusion_rad / kDeg;
      t["moon_min_illumination"] = e.tracker.moon_min_illumination;
    }
    if (e.tracker.max_rate_rad_s) t["max_rate_deg_s"] = *e.tracker.max_rate_rad_s / kDeg;
    if (e.tracker.reacquisition_s > 0) t["reacquisition_s"] = e.tracker.reacquisition_s;
    if (e.tracker.stars) {
      t["min_stars"] = e.tracker.stars->min_stars;
      t["star_magnitude_limit"] = e.tracker.stars->magnitude_limit;
    }
    if (e.position_m) t["position_m"] = {e.position_m->x, e.position_m->y, e.position_m->z};
    if (p.spacecraft) t["structure_clearance_deg"] = e.clearance_rad / kDeg;
    if (e.tracker.noise) {
      t["noise_cross_arcsec"] = e.tracker.noise->cross_rad / kArcsec;
      t["noise_roll_arcsec"] = e.tracker.noise->roll_rad / kArcsec;
    }
    if (e.given_as_vector) {
      t["boresight_body"] = vector_json(e.tracker.boresight_B);
    } else {
      t["az_deg"] = az / kDeg;
      t["el_deg"] = el_rad / kDeg;
    }
    if (e.region) {
      json polygons = json::array();
      for (const PolygonWithHoles& poly : e.region->polygons())
        polygons.push_back({{"outer", poly.outer}, {"holes", poly.holes}});
      t["region"] = polygons;
    }
    j["trackers"].push_back(t);
  }
}

namespace {
// How far axis_B lies inside the region (negative: outside), deg in the az/el plane.
double az_el_margin_deg(const Region& region, Vec3 axis_B) {
  double az = 0, el = 0;
  az_el_from_boresight(axis_B, az, el);
  return -region.signed_distance_deg(az / kDeg, el / kDeg);  // positive inside
}
}  // namespace

void warn_trackers(const Problem& p, std::vector<std::string>& w) {
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    const TrackerEntry& e = p.trackers[t];
    const std::string at = join_path("trackers", t) + ".";
    auto radians = [&](const std::string& key, double rad) {
      if (rad > 0.0 && rad < 2.0 * kDeg)
        w.push_back(at + key + ": " + warning_number(rad / kDeg) +
                    " deg looks like radians; exclusion angles are in deg");
    };
    // A rate limit is tested against the body rate, which only slews have: without
    // attitude.slew the attitude jumps between targets and the rate is 0 throughout.
    if (e.tracker.max_rate_rad_s && !p.flight.attitude.slew && !p.flight.attitude_table)
      w.push_back(at +
                  "max_rate_deg_s: the rate limit never applies: without attitude.slew the "
                  "attitude turns instantaneously and the body rate is 0 at every step; add "
                  "attitude.slew (max_rate_deg_s, max_accel_deg_s2) to fly the turns");
    // A region smaller than the head's own field of view: degrees typed as radians?
    if (e.region && !e.fixed) {
      const double fov_deg2 = 2.0 * kPi * (1.0 - std::cos(e.fov_rad / 2)) / (kDeg * kDeg);
      if (e.region->solid_angle_deg2() < fov_deg2)
        w.push_back(at + "region: it covers " + warning_number(e.region->solid_angle_deg2()) +
                    " deg^2 of sky, less than the tracker's own field of view (" +
                    warning_number(fov_deg2) +
                    " deg^2): a region's corners are az/el in deg (radians typed?)");
    }
    radians("sun_exclusion_deg", e.tracker.sun_exclusion_rad);
    radians("earth_exclusion_deg", e.tracker.earth_exclusion_rad);
    if (e.tracker.moon_exclusion_rad) radians("moon_exclusion_deg", *e.tracker.moon_exclusion_rad);
    if (e.region) {
      const double outside = -az_el_margin_deg(*e.region, e.tracker.boresight_B);
      if (e.fixed && outside > 1e-9)
        w.push_back(at + "fixed: the tracker is fixed " + warning_number(outside) +
                    " deg outside its own region (az/el plane); optimize keeps it there");
      for (std::size_t g = 0; g < e.region->polygons().size(); ++g) {
        const PolygonWithHoles& poly = e.region->polygons()[g];
        std::vector<const Ring*> rings = {&poly.outer};
        for (const Ring& h : poly.holes) rings.push_back(&h);
        for (const Ring* ring : rings)
          for (std::size_t k = 0; k < ring->size(); ++k) {
            const AzElPoint& u = (*ring)[k];
            const AzElPoint& v = (*ring)[(k + 1) % ring->size()];
            if (std::abs(v[0] - u[0]) > 180.0) {
              w.push_back(at + "region: an edge from az " + warning_number(u[0]) + " to az " +
                          warning_number(v[0]) + " deg spans " +
                          warning_number(std::abs(v[0] - u[0])) +
                          " deg of azimuth, the long way round; to cross the +-180 seam, "
                          "continue past it (e.g. 170 to 190)");
              break;
            }
          }
      }
    }
  }
}

std::optional<double> TrackerEntry::structure_margin_rad(Vec3 e) const {
  if (!structure_view) return std::nullopt;
  return structure_view->angular_distance(e) - clearance_rad;
}

std::shared_ptr<const std::vector<PartBlocking>> TrackerEntry::part_blocked(Vec3 e) const {
  if (part_views.empty()) return nullptr;
  auto table = std::make_shared<std::vector<PartBlocking>>();
  bool any = false;
  for (const auto& view : part_views) {
    table->push_back(part_blocking(view->blocked(e)));
    any = any || table->back().ever();
  }
  if (!any) return nullptr;  // never in the way: the fast path stays open
  return table;
}

std::vector<Tracker> Problem::tracker_list() const {
  std::vector<Tracker> out;
  for (const TrackerEntry& e : trackers) {
    out.push_back(e.tracker);
    const std::optional<double> margin = e.structure_margin_rad(e.tracker.boresight_B);
    out.back().obstructed = margin && *margin < 0.0;
    out.back().part_blocked = e.part_blocked(e.tracker.boresight_B);
  }
  return out;
}

std::size_t tracker_index(const Problem& p, const std::string& name, const std::string& option) {
  std::string names;
  for (std::size_t t = 0; t < p.trackers.size(); ++t) {
    if (p.trackers[t].tracker.name == name) return t;
    names += (t ? ", " : "") + p.trackers[t].tracker.name;
  }
  throw InputError(option, "no tracker named \"" + name + "\"; the problem has " + names);
}

std::vector<GeometryCheck> geometry_checks(const Problem& p) {
  std::vector<GeometryCheck> out;
  const auto& trackers = p.trackers;
  for (std::size_t t = 0; t < trackers.size(); ++t)
    if (trackers[t].region) {
      const double m = az_el_margin_deg(*trackers[t].region, trackers[t].tracker.boresight_B);
      out.push_back({join_path(join_path("trackers", t), "region"),
                     trackers[t].tracker.name + " inside its region", m, m});
    }
  const SeparationConstraints& c = p.constraints;
  for (std::size_t i = 0; i < trackers.size(); ++i)
    for (std::size_t j = i + 1; j < trackers.size(); ++j) {
      const double a =
          angle_between(trackers[i].tracker.boresight_B, trackers[j].tracker.boresight_B) / kDeg;
      const std::string pair = trackers[i].tracker.name + "-" + trackers[j].tracker.name;
      if (c.min_separation_rad > 0)
        out.push_back(
            {"constraints.min_tracker_separation_deg",
             pair + " at least " + warning_number(c.min_separation_rad / kDeg) + " deg apart", a,
             a - c.min_separation_rad / kDeg});
      if (c.max_separation_rad)
        out.push_back(
            {"constraints.max_tracker_separation_deg",
             pair + " at most " + warning_number(*c.max_separation_rad / kDeg) + " deg apart", a,
             *c.max_separation_rad / kDeg - a});
    }
  for (std::size_t t = 0; t < trackers.size(); ++t)
    if (const auto m = trackers[t].structure_margin_rad(trackers[t].tracker.boresight_B))
      out.push_back({join_path(join_path("trackers", t), "structure_clearance_deg"),
                     trackers[t].tracker.name + "'s " +
                         warning_number(trackers[t].clearance_rad / kDeg) +
                         " deg cone clear of the structure",
                     *m / kDeg + trackers[t].clearance_rad / kDeg, *m / kDeg});
  for (std::size_t d = 0; d < p.devices.size(); ++d) {
    const DeviceEntry& e = p.devices[d];
    if (e.region) {
      const double m = az_el_margin_deg(*e.region, e.device.axis_B);
      out.push_back({join_path(join_path("devices", d), "region"),
                     e.device.name + " inside its region", m, m});
    }
    if (e.min_tracker_separation_rad > 0 && !trackers.empty()) {
      double least = 180;
      for (const TrackerEntry& t : trackers)
        least = std::min(least, angle_between(e.device.axis_B, t.tracker.boresight_B) / kDeg);
      out.push_back({join_path(join_path("devices", d), "min_tracker_separation_deg"),
                     e.device.name + " at least " +
                         warning_number(e.min_tracker_separation_rad / kDeg) +
                         " deg from every head",
                     least, least - e.min_tracker_separation_rad / kDeg});
    }
  }
  return out;
}

double free_of_structure_deg2(const TrackerEntry& e, double grid_deg) {
  if (!e.structure_view) return e.region ? e.region->solid_angle_deg2() : kSphereDeg2;
  // The region (or the sphere) less the directions the structure obstructs, as polygons.
  const auto margin = [&](double az_deg, double el_deg) {
    return *e.structure_margin_rad(boresight_from_az_el(az_deg * kDeg, el_deg * kDeg));
  };
  return solid_angle_deg2(clear_part(e.region ? &*e.region : nullptr, margin, grid_deg));
}

}  // namespace stplace
