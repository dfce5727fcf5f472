#include "stplace/model/dynamics/orbit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stplace {

SecularRates secular_rates(const OrbitElements& el, const Constants& c, J2Switches sw) {
  const double a = el.semi_major_axis_m, e = el.eccentricity;
  const double n = std::sqrt(c.mu_m3_s2 / (a * a * a));
  const double p = a * (1.0 - e * e);
  const double q = c.j2 * (c.earth_radius_m / p) * (c.earth_radius_m / p);
  const double ci = std::cos(el.inclination_rad);
  SecularRates r;
  r.raan_rad_s = sw.node ? -1.5 * n * q * ci : 0.0;
  r.arg_perigee_rad_s = sw.perigee ? 0.75 * n * q * (5.0 * ci * ci - 1.0) : 0.0;
  r.mean_anomaly_rad_s =
      sw.mean_motion ? n * (1.0 + 0.75 * q * std::sqrt(1.0 - e * e) * (3.0 * ci * ci - 1.0)) : n;
  return r;
}

OrbitElements elements_from_radii(double rp, double ra) {
  OrbitElements el;
  el.semi_major_axis_m = 0.5 * (rp + ra);
  el.eccentricity = (ra - rp) / (ra + rp);
  return el;
}

OrbitElements elements_from_state(const StateVector& s, double mu) {
  const auto wrap = [](double x) {
    x = std::fmod(x, 2.0 * kPi);
    return x < 0 ? x + 2.0 * kPi : x;
  };
  const Vec3 r = s.r_m, v = s.v_m_s;
  const double rn = norm(r);
  const Vec3 h = cross(r, v);
  const double energy = 0.5 * dot(v, v) - mu / rn;
  if (!(energy < 0)) throw std::invalid_argument("the state is not a bound orbit");
  OrbitElements el;
  el.semi_major_axis_m = -mu / (2.0 * energy);
  const Vec3 e_vec = (1.0 / mu) * cross(v, h) - (1.0 / rn) * r;  // points at the perigee
  el.eccentricity = norm(e_vec);
  el.inclination_rad = std::acos(std::clamp(h.z / norm(h), -1.0, 1.0));
  const Vec3 node{-h.y, h.x, 0};  // z x h: towards the ascending node
  const bool equatorial = norm(node) < 1e-12 * norm(h);
  const Vec3 n_hat = equatorial ? Vec3{1, 0, 0} : normalized(node);
  el.raan_rad = equatorial ? 0.0 : wrap(std::atan2(n_hat.y, n_hat.x));
  // Angles measured in the orbit plane from the node, positive along the motion.
  const Vec3 m_hat = cross(normalized(h), n_hat);
  const double u = std::atan2(dot(r, m_hat), dot(r, n_hat));  // argument of latitude
  if (el.eccentricity < 1e-9) {
    el.eccentricity = 0;
    el.arg_perigee_rad = 0;
    el.mean_anomaly_rad = wrap(u);
    return el;
  }
  el.arg_perigee_rad = wrap(std::atan2(dot(e_vec, m_hat), dot(e_vec, n_hat)));
  const double nu = u - el.arg_perigee_rad;  // true anomaly
  const double e = el.eccentricity;
  const double E =
      2.0 * std::atan2(std::sqrt(1 - e) * std::sin(nu / 2), std::sqrt(1 + e) * std::cos(nu / 2));
  el.mean_anomaly_rad = wrap(E - e * std::sin(E));
  return el;
}

double sun_synchronous_inclination(double a, double e, const Constants& c) {
  const double n = std::sqrt(c.mu_m3_s2 / (a * a * a));
  const double p = a * (1.0 - e * e);
  const double q = c.j2 * (c.earth_radius_m / p) * (c.earth_radius_m / p);
  const double cos_i = -c.sun_synchronous_rate_rad_s() / (1.5 * n * q);
  if (!(std::abs(cos_i) <= 1.0)) return -1.0;
  return std::acos(cos_i);
}

double solve_kepler(double M, double e) {
  // Reduce M to [-pi, pi]: E - M is 2 pi periodic.
  const double turns = std::round(M / (2.0 * kPi));
  const double m = M - turns * 2.0 * kPi;
  // f(E) = E - e sin E - m is increasing (f' = 1 - e cos E >= 1 - e > 0) and
  // changes sign on [m - e, m + e]: Newton, falling back to bisection when a
  // step leaves the bracket, converges for every e < 1.
  double lo = m - e, hi = m + e;
  double E = e < 0.8 ? m : (m >= 0 ? kPi : -kPi);
  E = std::clamp(E, lo, hi);
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double f = E - e * std::sin(E) - m;
    if (f > 0)
      hi = E;
    else
      lo = E;
    const double fp = 1.0 - e * std::cos(E);
    double next = E - f / fp;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - E) < 1e-15 * (1.0 + std::abs(E))) {
      E = next;
      break;
    }
    E = next;
  }
  return E + turns * 2.0 * kPi;
}

Orbit::Orbit(const OrbitElements& elements, const Constants& constants, J2Switches switches)
    : elements_(elements),
      rates_(secular_rates(elements, constants, switches)),
      mean_motion_(std::sqrt(constants.mu_m3_s2 / std::pow(elements.semi_major_axis_m, 3))),
      cos_i_(std::cos(elements.inclination_rad)),
      sin_i_(std::sin(elements.inclination_rad)),
      b_over_a_(std::sqrt(1.0 - elements.eccentricity * elements.eccentricity)),
      sqrt_mu_a_(std::sqrt(constants.mu_m3_s2 * elements.semi_major_axis_m)),
      circular_speed_m_s_(std::sqrt(constants.mu_m3_s2 / elements.semi_major_axis_m)) {}

OrbitAngles Orbit::angles(double t) const {
  const double raan = elements_.raan_rad + rates_.raan_rad_s * t;
  const double argp = elements_.arg_perigee_rad + rates_.arg_perigee_rad_s * t;
  const double M = elements_.mean_anomaly_rad + rates_.mean_anomaly_rad_s * t;
  OrbitAngles a;
  a.cos_raan = std::cos(raan);
  a.sin_raan = std::sin(raan);
  if (circular()) {  // state_I reads u only
    a.cos_u = std::cos(argp + M);
    a.sin_u = std::sin(argp + M);
  } else {  // omega and M only
    a.cos_argp = std::cos(argp);
    a.sin_argp = std::sin(argp);
  }
  a.mean_anomaly_rad = M;
  return a;
}

StateVector Orbit::state_I(double t) const {
  return state_I(angles(t));
}

StateVector Orbit::elliptic_state_I(const OrbitAngles& an) const {
  const double a = elements_.semi_major_axis_m, e = elements_.eccentricity;
  const double cO = an.cos_raan, sO = an.sin_raan;
  const Vec3 N{cO, sO, 0.0};
  const Vec3 W{-sO * cos_i_, cO * cos_i_, sin_i_};
  const double E = solve_kepler(an.mean_anomaly_rad, e);
  const double cE = std::cos(E), sE = std::sin(E);
  const double xp = a * (cE - e), yp = a * b_over_a_ * sE;
  const double speed_factor = sqrt_mu_a_ / (a * (1.0 - e * cE));
  const double vxp = -speed_factor * sE, vyp = speed_factor * b_over_a_ * cE;
  const double cw = an.cos_argp, sw = an.sin_argp;
  const Vec3 P = cw * N + sw * W, Q = -sw * N + cw * W;
  return {xp * P + yp * Q, vxp * P + vyp * Q};
}

double angular_radius(double radius_m, double distance_m) {
  return std::asin(std::min(1.0, radius_m / distance_m));
}

double beta_angle(const StateVector& s, Vec3 sun_I) {
  const Vec3 h = normalized(cross(s.r_m, s.v_m_s));
  return std::asin(std::clamp(dot(h, sun_I), -1.0, 1.0));
}

double visible_sun_fraction(Vec3 r, Vec3 sun, double earth_radius_m, double sun_radius_m) {
  // The sunward half first (half the steps): decided_sun_fraction says 1 there too.
  if (in_full_sun_sunward(r, sun, earth_radius_m, sun_radius_m)) return 1.0;
  const double decided = decided_sun_fraction(r, sun, earth_radius_m, sun_radius_m);
  if (!std::isnan(decided)) return decided;
  const Vec3 to_sun = sun - r;
  const double sin_a = std::min(1.0, sun_radius_m / norm(to_sun));
  const double sin_b = std::min(1.0, earth_radius_m / norm(r));
  const double a = std::asin(sin_a), b = std::asin(sin_b);
  const double c = angle_between(-1.0 * r, to_sun);
  if (c >= a + b) return 1.0;
  if (c <= b - a) return 0.0;
  if (c <= a - b) return 1.0 - b * b / (a * a);  // the Earth inside the Sun's disc
  const double x = (c * c + a * a - b * b) / (2.0 * c);
  const double y = std::sqrt(std::max(0.0, a * a - x * x));
  const double A = a * a * std::acos(std::clamp(x / a, -1.0, 1.0)) +
                   b * b * std::acos(std::clamp((c - x) / b, -1.0, 1.0)) - c * y;
  return std::clamp(1.0 - A / (kPi * a * a), 0.0, 1.0);
}

double circular_eclipse_fraction(double h, double beta, double R) {
  const double arg = std::sqrt(h * h + 2.0 * R * h) / ((R + h) * std::cos(beta));
  if (arg >= 1.0) return 0.0;
  return std::acos(arg) / kPi;
}

}  // namespace stplace
