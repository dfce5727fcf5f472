#pragma once
// The Moon (docs/model.md section 11): its geocentric position from ERFA's
// eraMoon98 (the IAU SOFA routine), in GCRS axes, rotated into the model's
// inertial frame I (mean equator and equinox of date) by eraPmat06. Time: the
// model's JD (UTC), used as TT: the 69 s between them move the Moon by 0.01 deg.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "stplace/model/environment/sun.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

/// The Moon's geocentric position in I, m, at `days_since_j2000`; and its velocity, m/s.
struct MoonState {
  Vec3 r_m, v_m_s;
};
MoonState moon_state_I(double days_since_j2000);
/// The same with the GCRS-to-I (precession-bias) matrix given, row-major (eraPmat06's).
MoonState moon_state_I(double days_since_j2000, const double precession[3][3]);

/// Its illuminated fraction k = (1 - cos psi) / 2, psi the geocentric elongation (the
/// angle between the Moon and the Sun seen from the Earth's centre): 0 new, 1 full.
double moon_illumination(Vec3 moon_I, Vec3 sun_I);

/// The Moon over a window of time from exact positions 3600 s apart on one grid for
/// the whole process (t = i 3600 s after J2000, computed once and shared by every
/// track that crosses them), cubic Hermite between them (position and velocity at
/// both ends), held as one cubic polynomial a segment: within 2e-5 deg of the exact
/// direction over a year (tests/model/environment/test_moon.cpp), at a dozen flops a step
/// instead of eraMoon98's series (about 5 us a call).
class MoonTrack {
 public:
  /// Covers t in [t0_s, t1_s], s after `epoch_days` (days since J2000); `sun` gives the
  /// illuminated fraction at each sample. Thread-safe.
  MoonTrack(double epoch_days, double t0_s, double t1_s, const SunEphemeris& sun);
  /// The Moon's geocentric position in I at t (s after the epoch), m.
  Vec3 position_I_m(double t_s) const;
  /// Its illuminated fraction at t, linear between the samples' (its error is below
  /// 1e-6: the elongation turns 12 deg a day).
  double illumination(double t_s) const;
  /// Both at once (one segment look-up): what a flight asks for at every step, inline.
  void at(double t_s, Vec3& position_I_m, double& illumination) const {
    double u = 0;
    const Segment& s = segment(t_s, u);
    position_I_m = s.c0 + u * (s.c1 + u * (s.c2 + u * s.c3));
    illumination = s.k0 + u * s.dk;
  }
  /// at() at n times t_s[i] (s after the epoch), into x, y, z (m, I) and k: the same
  /// values, each run of times in one segment evaluated in a vector loop (the history
  /// build's blocks).
  void at_many(const double* t_s, std::size_t n, double* x, double* y, double* z, double* k) const;

 private:
  /// r(u) = c0 + u (c1 + u (c2 + u c3)), u in [0, 1) across the segment; the
  /// illuminated fraction k0 + u dk.
  struct Segment {
    Vec3 c0, c1, c2, c3;
    double k0, dk;
  };
  double t0_s_ = 0, per_sample_ = 0;  ///< the first sample, s after the epoch; 1 / 3600 s
  std::vector<Segment> segments_;
  /// The segment of t (the first before the window, the last after it) and u there.
  const Segment& segment(double t_s, double& u) const {
    const double x = (t_s - t0_s_) * per_sample_;
    const std::size_t last = segments_.size() - 1;
    const std::size_t i = !(x > 0.0) ? 0 : std::min(static_cast<std::size_t>(x), last);
    u = x - static_cast<double>(i);
    return segments_[i];
  }
};

}  // namespace stplace
