#pragma once
// The orbit (docs/model.md section 4): Kepler ellipse with first-order J2 secular
// drift of the node, the perigee and the mean anomaly; no drag. Positions in
// the inertial frame I, m and m/s; angles rad; time t in s from the epoch.
#include <algorithm>
#include <cmath>
#include <limits>

#include "stplace/model/constants.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

/// Osculating-free mean elements at the epoch.
struct OrbitElements {
  double semi_major_axis_m = 0;
  double eccentricity = 0;
  double inclination_rad = 0;
  double raan_rad = 0;  ///< right ascension of the ascending node at the epoch
  double arg_perigee_rad = 0;
  double mean_anomaly_rad = 0;  ///< at the epoch
};

/// Which secular J2 effects are on (`models.j2`, `j2_mean_motion` and the
/// extension keys `j2_node`, `j2_perigee`).
struct J2Switches {
  bool node = true;
  bool perigee = true;
  bool mean_motion = true;
};

/// Secular rates, rad/s (docs/model.md section 4, J2 first order).
struct SecularRates {
  double raan_rad_s = 0;
  double arg_perigee_rad_s = 0;
  double mean_anomaly_rad_s = 0;  ///< dM/dt, including the J2 term where switched on
};

/// The J2 rates of `elements` for the switches chosen (all zero J2 terms when off).
SecularRates secular_rates(const OrbitElements& elements, const Constants& constants,
                           J2Switches switches);

/// Elements from perigee and apogee radii (m): a = (rp + ra)/2, e = (ra - rp)/(ra + rp).
OrbitElements elements_from_radii(double perigee_radius_m, double apogee_radius_m);

/// The inclination (rad) whose J2 node rate is 360 deg per tropical year, for a, e.
/// Returns a negative value when no inclination gives that rate (orbit too high).
double sun_synchronous_inclination(double semi_major_axis_m, double eccentricity,
                                   const Constants& constants);

/// Solves Kepler's equation E - e sin E = M for E (rad), |residual| < 1e-12,
/// for every e in [0, 0.99] and any M (safeguarded Newton on the bracket M +- e).
double solve_kepler(double mean_anomaly_rad, double eccentricity);

/// Position and velocity in I.
struct StateVector {
  Vec3 r_m;
  Vec3 v_m_s;
};

/// The osculating Keplerian elements of a state in I (r m, v m/s; mu m^3/s^2); angles in
/// [0, 2 pi). Circular (e < 1e-9): the argument of perigee is 0 and the mean anomaly is
/// the argument of latitude; equatorial: the node is 0. Throws std::invalid_argument for
/// an unbound state (e >= 1).
OrbitElements elements_from_state(const StateVector& state_I, double mu_m3_s2);

/// The orbit's angles at one instant, as cosines and sines (what state_I needs;
/// a stepper supplies them without per-step trigonometry, see phase.hpp).
struct OrbitAngles {
  double cos_raan = 1, sin_raan = 0;  ///< node Omega
  double cos_u = 1, sin_u = 0;        ///< argument of latitude omega + M (circular orbits)
  double cos_argp = 1, sin_argp = 0;  ///< argument of perigee omega (elliptical orbits)
  double mean_anomaly_rad = 0;        ///< M (elliptical orbits)
};

class Orbit {
 public:
  Orbit(const OrbitElements& elements, const Constants& constants, J2Switches switches);

  /// State in I at t_s seconds after the epoch (the elements drift linearly with t).
  StateVector state_I(double t_s) const;
  /// State in I from the angles of one instant (the formulas of state_I(t)).
  StateVector state_I(const OrbitAngles& angles) const;
  /// The same for a circular orbit only (no branch: the history build's vector loop).
  StateVector circular_state_I(const OrbitAngles& angles) const;
  /// The angles at t_s, by direct trigonometry (only those state_I reads for this
  /// orbit: u when circular, omega and M otherwise).
  OrbitAngles angles(double t_s) const;
  bool circular() const { return elements_.eccentricity == 0.0; }

  const OrbitElements& elements() const { return elements_; }
  const SecularRates& rates() const { return rates_; }
  /// Keplerian mean motion sqrt(mu/a^3), rad/s.
  double mean_motion_rad_s() const { return mean_motion_; }
  /// Keplerian period 2 pi / n, s.
  double keplerian_period_s() const { return 2.0 * kPi / mean_motion_; }
  /// Nodal (draconitic) period 2 pi / (dM/dt + domega/dt), s: node to node.
  double nodal_period_s() const {
    return 2.0 * kPi / (rates_.mean_anomaly_rad_s + rates_.arg_perigee_rad_s);
  }

 private:
  OrbitElements elements_;
  SecularRates rates_;
  double mean_motion_;
  double cos_i_, sin_i_;
  double b_over_a_;            ///< sqrt(1 - e^2)
  double sqrt_mu_a_;           ///< sqrt(mu a), m^2/s
  double circular_speed_m_s_;  ///< sqrt(mu / a)

  StateVector elliptic_state_I(const OrbitAngles& angles) const;
};

// Inline for the circular orbit: the history build calls it at every step.
inline StateVector Orbit::state_I(const OrbitAngles& an) const {
  return elements_.eccentricity != 0.0 ? elliptic_state_I(an) : circular_state_I(an);
}

inline StateVector Orbit::circular_state_I(const OrbitAngles& an) const {
  const double cO = an.cos_raan, sO = an.sin_raan;
  const Vec3 N{cO, sO, 0.0};
  const Vec3 W{-sO * cos_i_, cO * cos_i_, sin_i_};
  const double cu = an.cos_u, su = an.sin_u;
  const Vec3 radial = cu * N + su * W, along = -su * N + cu * W;
  return {elements_.semi_major_axis_m * radial, circular_speed_m_s_ * along};
}

/// Angular radius of a sphere of radius `radius_m` seen from distance `distance_m`:
/// asin(min(1, R/d)), rad. (atan2(R, d) is the known wrong answer: 42.8 deg
/// instead of 68.0 deg at 500 km.)
double angular_radius(double radius_m, double distance_m);

/// Sun's angle above the orbit plane, rad, positive on the side of r x v.
double beta_angle(const StateVector& state_I, Vec3 sun_I);

/// The visible fraction of the Sun in the cylindrical shadow: 0 where r . S < 0 and
/// |r - (r . S) S| < R (docs/model.md section 6.2), else 1. Selects only: the history
/// build runs it over blocks of steps in a vector loop. Inline: it runs every step.
inline double cylindrical_sun_fraction(Vec3 r_I_m, Vec3 sun_I, double earth_radius_m) {
  const double along = dot(r_I_m, sun_I);
  const Vec3 perpendicular = r_I_m - along * sun_I;
  const double behind =
      dot(perpendicular, perpendicular) < earth_radius_m * earth_radius_m ? 0.0 : 1.0;
  return along < 0.0 ? behind : 1.0;
}

/// Cylindrical shadow: r . S < 0 and |r - (r . S) S| < R (docs/model.md section 6.2).
inline bool in_cylindrical_shadow(Vec3 r_I_m, Vec3 sun_I, double earth_radius_m) {
  return cylindrical_sun_fraction(r_I_m, sun_I, earth_radius_m) == 0.0;
}

/// The Sun's radius, m (the nominal 696 000 km; IAU 2015 B3 gives 695 700 km).
inline constexpr double kSunRadius_m = 696000e3;

/// The visible fraction nu of the solar disc from r (docs/model.md section 13; Montenbruck
/// and Gill, Satellite Orbits, 3.4.2): 1 in full Sun, 0 in the umbra, in between in
/// the penumbra. r and the Sun's geocentric position in the same axes, m.
double visible_sun_fraction(Vec3 r_I_m, Vec3 sun_position_I_m, double earth_radius_m,
                            double sun_radius_m = kSunRadius_m);

/// Whether r (m) is on the Sun's side of the Earth, high enough and the Sun (m, same axes)
/// far enough that the whole solar disc is visible: the first of visible_sun_fraction's
/// decisions (1), without a root (the history build skips the rest for blocks of steps
/// that all pass it).
inline bool in_full_sun_sunward(Vec3 r, Vec3 sun, double earth_radius_m,
                                double sun_radius_m = kSunRadius_m) {
  const double r2 = dot(r, r);
  return (dot(r, sun) >= r2) & (earth_radius_m * earth_radius_m <= 0.998 * r2) &
         (sun_radius_m * sun_radius_m <= 1e-3 * dot(sun, sun));
}

/// Where the conical shadow needs no cone at all (the history build's test for a whole
/// block of steps, selects only): 1 where r (m) is farther than m = 0.01 |r|^2 / R_E + 1 km
/// (at least 0.01 |r| + 1 km) from the cylinder of radius R_E behind the Earth or on the
/// Sun's side (in_full_sun_sunward), 0 where it is deeper than m inside the cylinder
/// behind the Earth, NaN elsewhere. The umbra and penumbra cones depart from the cylinder
/// by at most R_E (1 / cos f - 1) + x tan f at a distance x <= |r| behind the Earth, with
/// sin f = (R_S +- R_E) / D = 0.0047 at 1 au: under half of m, so visible_sun_fraction is
/// exactly this value wherever it is not NaN (tests/model/sensors/test_datasheet.cpp).
/// sun_I: the Sun's unit direction; sun_distance_m its distance.
inline double far_from_shadow_edges(Vec3 r, Vec3 sun_I, double sun_distance_m,
                                    double earth_radius_m) {
  constexpr double kUndecided = std::numeric_limits<double>::quiet_NaN();
  const double R_E = earth_radius_m;
  const double p = dot(r, sun_I), r2 = dot(r, r);
  const double d2 = r2 - p * p;                 // squared distance from the shadow's axis
  const double m = r2 * (0.01 / R_E) + 1000.0;  // the division is loop-invariant
  const bool lit =
      (d2 > (R_E + m) * (R_E + m)) | in_full_sun_sunward(r, sun_distance_m * sun_I, earth_radius_m);
  const bool deep = (p < 0.0) & (m < R_E) & (d2 < (R_E - m) * (R_E - m));
  return lit ? 1.0 : (deep ? 0.0 : kUndecided);
}

/// visible_sun_fraction's quick decisions, with selects only (the history build runs it
/// over blocks of steps in a vector loop): 1 in the sunward half and in full Sun, 0 deep
/// in the umbra, NaN where the exact formula must decide (the penumbra, near its edges).
/// visible_sun_fraction returns these values where it is not NaN.
inline double decided_sun_fraction(Vec3 r, Vec3 sun, double earth_radius_m,
                                   double sun_radius_m = kSunRadius_m) {
  constexpr double kUndecided = std::numeric_limits<double>::quiet_NaN();
  constexpr double kMargin = 1e-9;  // near either edge, the exact formula decides
  const double R_E = earth_radius_m, R_S = sun_radius_m;
  // The sunward half, without a root: r . (S - r) <= 0 puts the Earth's centre and the
  // Sun 90 deg or more apart (c >= 90 deg), beyond a + b when b < 87.5 deg (above 7 km
  // altitude) and a < 2 deg (the Sun farther than 32 solar radii).
  const Vec3 to_sun = sun - r;
  const double r_norm = norm(r), to_sun_norm = norm(to_sun);
  const double sin_a = std::min(1.0, R_S / to_sun_norm);
  const double sin_b = std::min(1.0, R_E / r_norm);
  // Most other steps are in full Sun or deep in the umbra: cos c against cos(a + b) and
  // cos(b - a), without the inverse trigonometry (the same decisions: the cosine falls
  // on [0, pi]).
  const double cos_a = std::sqrt(1.0 - sin_a * sin_a), cos_b = std::sqrt(1.0 - sin_b * sin_b);
  const double cos_c = -dot(r, to_sun) / (r_norm * to_sun_norm);
  const double deep = cos_c > cos_b * cos_a + sin_b * sin_a + kMargin ? 0.0 : kUndecided;
  const double umbra = sin_b > sin_a ? deep : kUndecided;  // c < b - a
  const double shadowed =
      cos_c < cos_a * cos_b - sin_a * sin_b - kMargin ? 1.0 : umbra;  // c > a + b
  return in_full_sun_sunward(r, sun, R_E, R_S) ? 1.0 : shadowed;
}

/// Closed-form shadow fraction of a circular orbit of altitude h_m, cylindrical
/// shadow, Sun at beta_rad above the plane: (1/pi) acos(sqrt(h^2 + 2 R h) / ((R + h) cos beta)).
double circular_eclipse_fraction(double altitude_m, double beta_rad, double earth_radius_m);

}  // namespace stplace
