#include "stplace/model/dynamics/orbit_summary.hpp"

#include <cmath>
#include <cstddef>

namespace stplace {

OrbitSummary summarize_orbit(const FlightSetup& setup) {
  const Orbit orbit(setup.elements, setup.constants, setup.j2);
  const SunEphemeris sun(setup.sun_model, setup.epoch);
  OrbitSummary out;
  const OrbitElements& el = orbit.elements();
  const double R = setup.constants.earth_radius_m;
  out.semi_major_axis_m = el.semi_major_axis_m;
  out.eccentricity = el.eccentricity;
  out.inclination_rad = el.inclination_rad;
  out.raan_rad = std::fmod(el.raan_rad, 2.0 * kPi);
  if (out.raan_rad < 0) out.raan_rad += 2.0 * kPi;
  out.perigee_altitude_m = el.semi_major_axis_m * (1.0 - el.eccentricity) - R;
  out.apogee_altitude_m = el.semi_major_axis_m * (1.0 + el.eccentricity) - R;
  out.keplerian_period_s = orbit.keplerian_period_s();
  out.nodal_period_s = orbit.nodal_period_s();
  out.rates = orbit.rates();
  const double tolerance = 0.005 * kDeg / kSecondsPerDay;
  out.sun_synchronous =
      std::abs(out.rates.raan_rad_s - setup.constants.sun_synchronous_rate_rad_s()) <= tolerance;
  const double d0 = setup.epoch.days_since_j2000;
  out.beta_rad = beta_angle(orbit.state_I(0.0), sun.direction_I(d0));
  // Fractions of the first Keplerian period P in the umbra and the penumbra, sampled every
  // second: t_j = j s, j = 0 .. N - 1, N = ceil(P / 1 s) (docs/model.md 13), the
  // interface's own sampling, so that an implementation of it counts the same samples.
  // Against the continuous fractions the error is at most two samples, 0.0004 for 95 min.
  const double period = out.keplerian_period_s;
  const double dt_s = 1.0;
  const auto samples = static_cast<std::size_t>(std::ceil(period / dt_s));
  std::size_t umbra = 0, penumbra = 0;
  const bool yaw = setup.attitude.yaw_steering;
  if (yaw) out.largest_yaw_rad = 0.0;
  for (std::size_t j = 0; j < samples; ++j) {
    const double t = dt_s * static_cast<double>(j);
    const double day = d0 + t / kSecondsPerDay;
    const StateVector st = orbit.state_I(t);
    const double nu =
        sun_fraction(setup.eclipse, st.r_m, sun.direction_I(day), sun.distance_au_at(day), R);
    umbra += nu <= 0.0;
    penumbra += nu > 0.0 && nu < 1.0;
    if (!yaw) continue;
    const auto cs = yaw_steering_cs(st, dcm_IL(st), setup.attitude.earth_rotation_rad_s);
    const double psi = std::abs(std::atan2(cs[1], cs[0]));
    if (psi > *out.largest_yaw_rad) out.largest_yaw_rad = psi, out.largest_yaw_at_s = t;
  }
  out.eclipse_fraction = out.umbra_fraction =
      static_cast<double>(umbra) / static_cast<double>(samples);
  out.penumbra_fraction = static_cast<double>(penumbra) / static_cast<double>(samples);
  out.moon_illumination = moon_illumination(moon_state_I(d0).r_m, sun.direction_I(d0));
  return out;
}

}  // namespace stplace
