#pragma once
// Tabulated orbits and attitudes (orbit.oem_file, attitude.aem_file: docs/model.md
// section 18), in the model's inertial frame I (mean equator and equinox of date,
// section 3) and seconds after the problem's epoch (UTC scale, section 2), interpolated
// at every step instead of the Keplerian orbit and the attitude modes.
#include <cstddef>
#include <string>
#include <vector>

#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

/// A unit quaternion, scalar first. For the body-to-inertial rotation m (columns: body
/// axes in I), v_I = q v_B q*.
struct Quaternion {
  double w = 1, x = 0, y = 0, z = 0;
};

/// The unit quaternion of a rotation matrix (Shepperd's method), scalar first, w >= 0.
Quaternion quaternion_of(const Mat3& m);
/// The rotation matrix of a unit quaternion (normalised first).
Mat3 matrix_of(Quaternion q);
/// a b: the rotation b, then a (as matrices: matrix_of(a) * matrix_of(b)).
Quaternion operator*(const Quaternion& a, const Quaternion& b);
inline Quaternion conjugate(const Quaternion& q) {
  return {q.w, -q.x, -q.y, -q.z};
}
/// Spherical linear interpolation from a (tau = 0) to b (tau = 1) along the shorter arc.
Quaternion slerp(Quaternion a, Quaternion b, double tau);

/// a b of two rotation matrices.
Mat3 multiply(const Mat3& a, const Mat3& b);
Mat3 transpose(const Mat3& m);

/// How an ephemeris is interpolated between its records (the OEM's INTERPOLATION).
enum class Interpolation { lagrange, hermite, linear };

/// One orbit record: t in s after the problem's epoch, position m and velocity m/s in I.
struct OrbitRecord {
  double t_s = 0;
  Vec3 r_m, v_m_s;
};

/// Records interpolated as one piece (an OEM segment): times strictly increasing.
struct OrbitSegment {
  std::vector<OrbitRecord> records;
  Interpolation method = Interpolation::lagrange;
  /// The polynomial's degree: Lagrange through degree + 1 records, Hermite through
  /// (degree + 1) / 2 records (positions and velocities), linear 1.
  int degree = 5;
};

/// A tabulated orbit. Lagrange interpolates each component of r and v through the
/// degree + 1 records nearest t (a window centred on t, moved inwards at the segment's
/// ends); Hermite interpolates r from r and v at ceil((degree + 1) / 2) records and
/// takes v as its derivative.
class OrbitEphemeris {
 public:
  explicit OrbitEphemeris(std::vector<OrbitSegment> segments);
  /// The state at t (s after the epoch), in I; t must be covered (covers()).
  StateVector state_I(double t_s) const;
  /// Whether every instant of [t0_s, t1_s] lies in a segment (segments that touch or
  /// overlap count as one).
  bool covers(double t0_s, double t1_s) const;
  double start_s() const;
  double stop_s() const;
  const std::vector<OrbitSegment>& segments() const { return segments_; }

 private:
  std::vector<OrbitSegment> segments_;
};

/// One attitude record: t in s after the epoch, the body-to-I rotation.
struct AttitudeRecord {
  double t_s = 0;
  Quaternion q_IB;
};

/// A tabulated attitude: slerp between consecutive records, so the body turns at a
/// constant rate about a fixed axis within each interval.
class AttitudeEphemeris {
 public:
  explicit AttitudeEphemeris(std::vector<AttitudeRecord> records);
  /// The body-to-I rotation at t (columns: body axes in I), and the inertial body rate
  /// in body axes, rad/s (the interval's constant slerp rate; 0 at a single record).
  Mat3 dcm_IB(double t_s, Vec3* rate_B = nullptr) const;
  bool covers(double t0_s, double t1_s) const;
  double start_s() const { return records_.front().t_s; }
  double stop_s() const { return records_.back().t_s; }
  std::size_t size() const { return records_.size(); }

 private:
  std::vector<AttitudeRecord> records_;
};

/// The rotation from EME2000 (the J2000 mean equator and equinox) into I at t (days since
/// J2000, used as TT): ERFA's precession matrix. GCRF adds the frame bias (eraBp06).
Mat3 eme2000_to_I(double days_since_j2000);
Mat3 gcrf_to_I(double days_since_j2000);

/// TAI - UTC in s at a UTC instant (ERFA's leap-second table, eraDat); 37 s since 2017.
double tai_minus_utc_s(double days_since_j2000_utc);

}  // namespace stplace
