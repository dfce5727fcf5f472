#include "stplace/simulation/skymap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "stplace/core/error.hpp"
#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/environment/stars.hpp"
#include "stplace/model/kernels/devices.hpp"
#include "stplace/model/kernels/kernels.hpp"
#include "stplace/simulation/parallel.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {
namespace {

std::vector<double> axis(double lo, double hi, double step, bool include_hi) {
  std::vector<double> v;
  for (std::size_t i = 0;; ++i) {
    const double x = lo + static_cast<double>(i) * step;  // no accumulated rounding
    if (include_hi ? x > hi + 1e-9 : x >= hi - 1e-9) break;
    v.push_back(x);
  }
  return v;
}

// The grid's axes, validated: the options' errors name them.
void make_grid(const SkyMapRequest& q, std::size_t max_directions, std::vector<double>& az,
               std::vector<double>& el) {
  if (!(q.grid_deg > 0 && q.grid_deg <= 90))
    throw InputError("--grid-deg", "must be in (0, 90] deg, got " + std::to_string(q.grid_deg));
  if (!(q.az_min_deg >= -360 && q.az_max_deg <= 360 && q.az_min_deg < q.az_max_deg))
    throw InputError("--az", "expected MIN,MAX with -360 <= MIN < MAX <= 360 deg");
  if (!(q.el_min_deg >= -90 && q.el_max_deg <= 90 && q.el_min_deg <= q.el_max_deg))
    throw InputError("--el", "expected MIN,MAX with -90 <= MIN <= MAX <= 90 deg");
  // Counted before the axes are built: a grid of 1e-9 deg would take terabytes first.
  const double most = ((q.az_max_deg - q.az_min_deg) / q.grid_deg + 2) *
                      ((q.el_max_deg - q.el_min_deg) / q.grid_deg + 2);
  if (most > 4.0 * static_cast<double>(max_directions)) {
    char about[32];
    std::snprintf(about, sizeof about, "%.3g", most);
    throw InputError("--grid-deg", std::string("asks for about ") + about +
                                       " directions; the limit is " +
                                       std::to_string(max_directions));
  }
  az = axis(q.az_min_deg, q.az_max_deg, q.grid_deg, false);
  el = axis(q.el_min_deg, q.el_max_deg, q.grid_deg, true);
  const std::size_t D = az.size() * el.size();
  if (D > max_directions)
    throw InputError("--grid-deg", "asks for " + std::to_string(D) + " directions; the limit is " +
                                       std::to_string(max_directions));
}

}  // namespace

const std::vector<double>& DeviceSkyMap::layer(DeviceField field) const {
  for (std::size_t i = 0; i < fields.size(); ++i)
    if (fields[i] == field) return layers[i];
  throw std::invalid_argument("DeviceSkyMap::layer: the device has no such field");
}

DeviceSkyMap compute_device_map(const FlightSetup& f, const Device& device, const SkyMapRequest& q,
                                int threads, bool first_field_only) {
  DeviceSkyMap map;
  make_grid(q, 200'000, map.az_deg, map.el_deg);
  const std::size_t D = map.az_deg.size() * map.el_deg.size();
  const std::size_t R = f.replications, K = f.steps();
  map.steps = K;
  map.replications = R;
  // Every direction's counter reads each tile while it is in the caches.
  std::vector<std::vector<DeviceCounts>> counts(R, std::vector<DeviceCounts>(D));
  parallel_for(R, threads, [&](std::size_t r, std::size_t) {
    std::vector<DeviceCounter> counters;
    counters.reserve(D);
    for (std::size_t i = 0; i < map.az_deg.size(); ++i)
      for (std::size_t j = 0; j < map.el_deg.size(); ++j) {
        Device d = device;  // the same conversion as a device's az_deg/el_deg in a file
        d.axis_B = boresight_from_az_el(map.az_deg[i] * kDeg, map.el_deg[j] * kDeg);
        // The view factor's sums only where a layer shows them.
        counters.emplace_back(
            d, f.constants.earth_radius_m,
            !first_field_only || device_fields(device.type)[0] == DeviceField::earth_view_factor);
      }
    fly_in_tiles(f, r, kTileSteps, [&](const AttitudeHistory& tile) {
      for (DeviceCounter& c : counters) c.add(tile, 0, tile.steps);
    });
    for (std::size_t d = 0; d < D; ++d) counts[r][d] = counters[d].result();
  });
  const double period_s = Orbit(f.elements, f.constants, f.j2).keplerian_period_s();
  map.fields = device_fields(device.type);
  if (first_field_only) map.fields.resize(1);
  map.layers.assign(map.fields.size(), std::vector<double>(D));
  std::vector<std::vector<DeviceCounts>> one(R, std::vector<DeviceCounts>(1));
  for (std::size_t d = 0; d < D; ++d) {
    for (std::size_t r = 0; r < R; ++r) one[r][0] = counts[r][d];
    const Evaluation::PerDevice pd = aggregate_devices(one, K, f.step_s, period_s)[0];
    for (std::size_t i = 0; i < map.fields.size(); ++i)
      map.layers[i][d] = device_field_value(pd, map.fields[i]);
  }
  return map;
}

namespace {

// What a map request may ask of these trackers.
void check_request(std::span<const Tracker> trackers, const SkyMapRequest& q) {
  if (q.tracker >= trackers.size()) throw InputError("--tracker", "no such tracker");
  const std::size_t n_trackers = trackers.size();
  if (q.gain_term) {
    if (n_trackers < 2) throw InputError("--what", "a gain map needs at least one other tracker");
    if (q.gain_term->kind != ObjectiveTerm::Kind::at_least || q.gain_term->m < 1 ||
        q.gain_term->m > static_cast<int>(n_trackers))
      throw InputError("--gain-term",
                       "expected at_least_<m> with m in 1.." + std::to_string(n_trackers));
  }
}

// The grid's boresights as single-precision columns, direction d = i_az * n_el + i_el.
struct GridDirections {
  std::vector<float> x, y, z;
};
GridDirections grid_directions(const SkyMap& map) {
  const std::size_t D = map.az_deg.size() * map.el_deg.size();
  GridDirections g{std::vector<float>(D), std::vector<float>(D), std::vector<float>(D)};
  for (std::size_t i = 0; i < map.az_deg.size(); ++i)
    for (std::size_t j = 0; j < map.el_deg.size(); ++j) {
      // The same conversion as a tracker's az_deg/el_deg in a problem file.
      const Vec3 e = boresight_from_az_el(map.az_deg[i] * kDeg, map.el_deg[j] * kDeg);
      const std::size_t d = i * map.el_deg.size() + j;
      g.x[d] = static_cast<float>(e.x);
      g.y[d] = static_cast<float>(e.y);
      g.z[d] = static_cast<float>(e.z);
    }
  return g;
}

// Every direction's counts, replication r's at [r * D + d]; baseline[r]: the steps the
// other trackers alone already count for a gain map's term.
struct GridCounts {
  std::vector<std::uint32_t> sky, sun, earth, masked, moon;
  std::vector<std::uint64_t> baseline;
};

// The layers from the counts, each mean taken exactly as evaluate takes it.
void fill_layers(const GridCounts& c, const SkyMapRequest& q, std::size_t R, std::size_t D,
                 std::size_t K, SkyMap& map) {
  const std::vector<std::uint32_t>&sky = c.sky, &sun = c.sun, &earth = c.earth, &masked = c.masked,
        &moon = c.moon;
  const std::vector<std::uint64_t>& baseline = c.baseline;
  const auto Kd = static_cast<double>(K);
  auto mean_of = [&](const std::vector<std::uint32_t>& counts, std::size_t d) {
    std::vector<double> per(R);
    for (std::size_t r = 0; r < R; ++r) per[r] = static_cast<double>(counts[r * D + d]) / Kd;
    return estimate(per).mean;
  };
  map.t_rel.resize(D);
  map.sun_blinded.resize(D);
  map.earth_blocked.resize(D);
  map.moon_blinded.resize(D);
  for (std::size_t d = 0; d < D; ++d) {
    map.t_rel[d] = mean_of(sky, d);
    map.sun_blinded[d] = mean_of(sun, d);
    map.earth_blocked[d] = mean_of(earth, d);
    map.moon_blinded[d] = mean_of(moon, d);
  }
  if (q.gain_term) {
    map.gain_term = q.gain_term->key();
    std::vector<double> base(R);
    for (std::size_t r = 0; r < R; ++r) base[r] = static_cast<double>(baseline[r]) / Kd;
    map.gain_baseline = estimate(base).mean;
    map.gain.resize(D);
    for (std::size_t d = 0; d < D; ++d) {
      std::vector<double> with(R);
      for (std::size_t r = 0; r < R; ++r)
        with[r] = static_cast<double>(baseline[r] + masked[r * D + d]) / Kd;
      map.gain[d] = estimate(with).mean - map.gain_baseline;
    }
  }
}

// docs/model.md 21 on the map: per direction the steps with the stars, and T_rel again with
// the star test (a step must see sky and have them), one direction at a time.
void star_layers(const FlightSetup& f, const Tracker& tracker, SkyMap& map, int threads) {
  const std::size_t n_el = map.el_deg.size(), D = map.az_deg.size() * n_el;
  const std::size_t R = f.replications;
  std::vector<std::uint32_t> rich_steps(R * D), good_steps(R * D);
  parallel_for(R, threads, [&](std::size_t r, std::size_t) {
    std::vector<std::uint8_t> sky(kTileSteps), rich(kTileSteps);
    Tracker t = tracker;
    t.max_rate_rad_s.reset();  // the map's T_rel is the sky's (no delivery rule)
    t.reacquisition_s = 0;
    fly_in_tiles(f, r, kTileSteps, [&](const AttitudeHistory& tile) {
      for (std::size_t d = 0; d < D; ++d) {
        t.boresight_B =
            boresight_from_az_el(map.az_deg[d / n_el] * kDeg, map.el_deg[d % n_el] * kDeg);
        evaluate_tracker(tile, 0, tile.steps, t, f.constants.earth_radius_m, sky.data());
        TrackerCounts counts;
        star_verdicts(t, tile, 0, tile.steps, rich.data(), counts, false);
        std::uint32_t good = 0;
        for (std::size_t k = 0; k < tile.steps; ++k) good += sky[k] & rich[k];
        rich_steps[r * D + d] += static_cast<std::uint32_t>(tile.steps - counts.star_poor);
        good_steps[r * D + d] += good;
      }
    });
  });
  const auto K = static_cast<double>(f.steps());
  map.stars.resize(D);
  for (std::size_t d = 0; d < D; ++d) {
    std::vector<double> with(R), good(R);
    for (std::size_t r = 0; r < R; ++r) {
      with[r] = rich_steps[r * D + d] / K;
      good[r] = good_steps[r * D + d] / K;
    }
    map.stars[d] = estimate(with).mean;
    map.t_rel[d] = estimate(good).mean;
  }
}

}  // namespace

SkyMap compute_sky_map(const FlightSetup& f, std::span<const Tracker> trackers,
                       const SkyMapRequest& q, int threads) {
  SkyMap map;
  make_grid(q, 2'000'000, map.az_deg, map.el_deg);
  check_request(trackers, q);
  const GridDirections g = grid_directions(map);
  const std::vector<float>&dx = g.x, &dy = g.y, &dz = g.z;
  const std::size_t D = dx.size(), n_trackers = trackers.size();
  const std::size_t R = f.replications, K = f.steps();
  map.steps = K;
  map.replications = R;
  const Tracker& exclusion = trackers[q.tracker];
  // Per-replication counts, so that every mean is taken exactly as evaluate takes it.
  GridCounts c{std::vector<std::uint32_t>(R * D), std::vector<std::uint32_t>(R * D),
               std::vector<std::uint32_t>(R * D), std::vector<std::uint32_t>(R * D),
               std::vector<std::uint32_t>(R * D), std::vector<std::uint64_t>(R, 0)};
  std::vector<std::uint32_t>&sky = c.sky, &sun = c.sun, &earth = c.earth, &masked = c.masked,
  &moon = c.moon;
  std::vector<std::uint64_t>& baseline = c.baseline;
  // Each replication is flown one tile at a time (memory does not grow with the
  // duration); the counts of every direction add up over tiles.
  std::vector<Tracker> others;  // a gain map's fixed trackers
  for (std::size_t t = 0; t < n_trackers; ++t)
    if (t != q.tracker) others.push_back(trackers[t]);
  const PlacementTests others_tests(others, f.constants.earth_radius_m);
  parallel_for(R, threads, [&](std::size_t r, std::size_t) {
    std::vector<std::uint8_t> c_k(kTileSteps), mask(kTileSteps);
    std::vector<TrackerCounts> unused(others.size());
    fly_in_tiles(f, r, kTileSteps, [&](const AttitudeHistory& tile) {
      const std::size_t n = tile.steps;
      if (q.gain_term) {
        // c_k of the others; the candidate adds to A_m exactly where c_k = m - 1.
        evaluate_trackers(tile, 0, n, others_tests, c_k.data(), unused.data(), true);
        const auto m = static_cast<unsigned>(q.gain_term->m);
        for (std::size_t k = 0; k < n; ++k) {
          mask[k] = c_k[k] == m - 1;
          baseline[r] += c_k[k] >= m;
        }
      }
      evaluate_directions(tile, exclusion, f.constants.earth_radius_m, {dx, dy, dz},
                          q.gain_term ? mask.data() : nullptr,
                          {&sky[r * D], &sun[r * D], &earth[r * D], &masked[r * D], &moon[r * D]});
    });
  });

  fill_layers(c, q, R, D, K, map);
  if (exclusion.stars) star_layers(f, exclusion, map, threads);
  return map;
}

}  // namespace stplace
