#include "stplace/model/dynamics/ephemeris.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <erfa.h>

#include "stplace/model/constants.hpp"

namespace stplace {

Quaternion quaternion_of(const Mat3& m) {
  const double m00 = m.col[0].x, m11 = m.col[1].y, m22 = m.col[2].z;
  const double m01 = m.col[1].x, m10 = m.col[0].y, m02 = m.col[2].x, m20 = m.col[0].z;
  const double m12 = m.col[2].y, m21 = m.col[1].z;
  const double tr = m00 + m11 + m22;
  Quaternion q{};
  // From the largest of the four squared components: no division by a small number.
  if (tr >= m00 && tr >= m11 && tr >= m22) {
    q.w = 0.5 * std::sqrt(1.0 + tr);
    q.x = (m21 - m12) / (4 * q.w), q.y = (m02 - m20) / (4 * q.w), q.z = (m10 - m01) / (4 * q.w);
  } else if (m00 >= m11 && m00 >= m22) {
    q.x = 0.5 * std::sqrt(1.0 + m00 - m11 - m22);
    q.w = (m21 - m12) / (4 * q.x), q.y = (m01 + m10) / (4 * q.x), q.z = (m02 + m20) / (4 * q.x);
  } else if (m11 >= m22) {
    q.y = 0.5 * std::sqrt(1.0 - m00 + m11 - m22);
    q.w = (m02 - m20) / (4 * q.y), q.x = (m01 + m10) / (4 * q.y), q.z = (m12 + m21) / (4 * q.y);
  } else {
    q.z = 0.5 * std::sqrt(1.0 - m00 - m11 + m22);
    q.w = (m10 - m01) / (4 * q.z), q.x = (m02 + m20) / (4 * q.z), q.y = (m12 + m21) / (4 * q.z);
  }
  if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};
  return q;
}

Mat3 matrix_of(Quaternion q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  const double w = q.w / n, x = q.x / n, y = q.y / n, z = q.z / n;
  Mat3 m;
  m.col[0] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
  m.col[1] = {2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)};
  m.col[2] = {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
  return m;
}

Quaternion operator*(const Quaternion& a, const Quaternion& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Quaternion slerp(Quaternion a, Quaternion b, double tau) {
  double c = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (c < 0) {  // q and -q are the same rotation: take the shorter way
    b = {-b.w, -b.x, -b.y, -b.z};
    c = -c;
  }
  double ka = 1 - tau, kb = tau;
  if (c < 1 - 1e-12) {
    const double theta = std::acos(std::min(1.0, c)), s = std::sin(theta);
    ka = std::sin((1 - tau) * theta) / s;
    kb = std::sin(tau * theta) / s;
  }
  Quaternion q{ka * a.w + kb * b.w, ka * a.x + kb * b.x, ka * a.y + kb * b.y, ka * a.z + kb * b.z};
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 m;
  for (int j = 0; j < 3; ++j) m.col[j] = apply(a, b.col[j]);
  return m;
}

Mat3 transpose(const Mat3& m) {
  Mat3 t;
  t.col[0] = {m.col[0].x, m.col[1].x, m.col[2].x};
  t.col[1] = {m.col[0].y, m.col[1].y, m.col[2].y};
  t.col[2] = {m.col[0].z, m.col[1].z, m.col[2].z};
  return t;
}

namespace {

// The segment holding t (the first whose span contains it), or nullptr.
template <typename Segments>
const OrbitSegment* segment_at(const Segments& segments, double t) {
  for (const OrbitSegment& s : segments)
    if (t >= s.records.front().t_s && t <= s.records.back().t_s) return &s;
  return nullptr;
}

// n records around t in [0, size): the window centred on t, moved inwards at the ends.
std::size_t window_start(const std::vector<OrbitRecord>& r, double t, std::size_t n) {
  const auto after = std::upper_bound(r.begin(), r.end(), t,
                                      [](double x, const OrbitRecord& rec) { return x < rec.t_s; });
  const std::ptrdiff_t i = (after - r.begin()) - static_cast<std::ptrdiff_t>(n / 2);
  const std::ptrdiff_t last = static_cast<std::ptrdiff_t>(r.size() - n);
  return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i, 0, last));
}

Vec3 component_sum(const std::vector<OrbitRecord>& r, std::size_t first, const double* w,
                   std::size_t n, bool velocity) {
  Vec3 sum{0, 0, 0};
  for (std::size_t j = 0; j < n; ++j)
    sum = sum + w[j] * (velocity ? r[first + j].v_m_s : r[first + j].r_m);
  return sum;
}

// Lagrange: every component through n records; the basis weights once for all six.
StateVector lagrange(const std::vector<OrbitRecord>& r, double t, std::size_t n) {
  const std::size_t first = window_start(r, t, n);
  double w[32];
  for (std::size_t j = 0; j < n; ++j) {
    double l = 1;
    for (std::size_t m = 0; m < n; ++m)
      if (m != j) l *= (t - r[first + m].t_s) / (r[first + j].t_s - r[first + m].t_s);
    w[j] = l;
  }
  return {component_sum(r, first, w, n, false), component_sum(r, first, w, n, true)};
}

// Hermite: position from positions and velocities at n records (degree 2n - 1), by
// Newton's divided differences on doubled nodes; velocity as the polynomial's derivative.
StateVector hermite(const std::vector<OrbitRecord>& r, double t, std::size_t n) {
  const std::size_t first = window_start(r, t, n);
  StateVector out;
  for (int axis = 0; axis < 3; ++axis) {
    const auto pick = [axis](Vec3 v) { return axis == 0 ? v.x : axis == 1 ? v.y : v.z; };
    double z[64], q[64];
    const std::size_t m = 2 * n;
    for (std::size_t j = 0; j < n; ++j) {
      z[2 * j] = z[2 * j + 1] = r[first + j].t_s;
      q[2 * j] = q[2 * j + 1] = pick(r[first + j].r_m);
    }
    // Divided differences in place: q[i] becomes f[z0..zi].
    for (std::size_t level = 1; level < m; ++level)
      for (std::size_t i = m - 1; i >= level; --i) {
        const double dz = z[i] - z[i - level];
        q[i] = dz == 0.0 ? pick(r[first + i / 2].v_m_s) : (q[i] - q[i - 1]) / dz;
      }
    // Horner for the value and the derivative of the Newton form.
    double p = q[m - 1], dp = 0;
    for (std::size_t i = m - 1; i-- > 0;) {
      dp = dp * (t - z[i]) + p;
      p = p * (t - z[i]) + q[i];
    }
    if (axis == 0) out.r_m.x = p, out.v_m_s.x = dp;
    if (axis == 1) out.r_m.y = p, out.v_m_s.y = dp;
    if (axis == 2) out.r_m.z = p, out.v_m_s.z = dp;
  }
  return out;
}

}  // namespace

OrbitEphemeris::OrbitEphemeris(std::vector<OrbitSegment> segments)
    : segments_(std::move(segments)) {
  if (segments_.empty()) throw std::invalid_argument("an orbit ephemeris needs a segment");
  for (const OrbitSegment& s : segments_)
    if (s.records.empty()) throw std::invalid_argument("an orbit segment needs a record");
  std::sort(segments_.begin(), segments_.end(), [](const OrbitSegment& a, const OrbitSegment& b) {
    return a.records.front().t_s < b.records.front().t_s;
  });
}

StateVector OrbitEphemeris::state_I(double t) const {
  const OrbitSegment* s = segment_at(segments_, t);
  if (!s) throw std::out_of_range("the orbit ephemeris does not cover the instant asked for");
  const std::vector<OrbitRecord>& r = s->records;
  if (r.size() == 1) return {r[0].r_m, r[0].v_m_s};
  const std::size_t available = r.size();
  switch (s->method) {
    case Interpolation::hermite: {
      const std::size_t n = std::clamp<std::size_t>(static_cast<std::size_t>((s->degree + 2) / 2),
                                                    1, std::min<std::size_t>(available, 16));
      return hermite(r, t, n);
    }
    case Interpolation::linear:
      return lagrange(r, t, 2);
    case Interpolation::lagrange:
    default:
      return lagrange(r, t,
                      std::clamp<std::size_t>(static_cast<std::size_t>(s->degree + 1), 2,
                                              std::min<std::size_t>(available, 32)));
  }
}

bool OrbitEphemeris::covers(double t0, double t1) const {
  double reach = t0;  // everything before reach is covered
  for (const OrbitSegment& s : segments_) {
    if (s.records.front().t_s > reach) break;
    reach = std::max(reach, s.records.back().t_s);
    if (reach >= t1) return true;
  }
  return reach >= t1 && t0 >= segments_.front().records.front().t_s;
}

double OrbitEphemeris::start_s() const {
  return segments_.front().records.front().t_s;
}

double OrbitEphemeris::stop_s() const {
  double stop = segments_.front().records.back().t_s;
  for (const OrbitSegment& s : segments_) stop = std::max(stop, s.records.back().t_s);
  return stop;
}

AttitudeEphemeris::AttitudeEphemeris(std::vector<AttitudeRecord> records)
    : records_(std::move(records)) {
  if (records_.empty()) throw std::invalid_argument("an attitude ephemeris needs a record");
}

Mat3 AttitudeEphemeris::dcm_IB(double t, Vec3* rate_B) const {
  const auto after =
      std::upper_bound(records_.begin(), records_.end(), t,
                       [](double x, const AttitudeRecord& rec) { return x < rec.t_s; });
  std::size_t i = static_cast<std::size_t>(after - records_.begin());
  i = i == 0 ? 0 : i - 1;
  if (i + 1 >= records_.size()) {  // at (or, rounding, past) the last record
    if (rate_B) *rate_B = {0, 0, 0};
    return matrix_of(records_.back().q_IB);
  }
  const AttitudeRecord &a = records_[i], &b = records_[i + 1];
  const double dt = b.t_s - a.t_s;
  const double tau = std::clamp((t - a.t_s) / dt, 0.0, 1.0);
  if (rate_B) {
    // The interval's relative rotation in body axes, q_a* q_b = (cos h, sin h axis):
    // a constant rate 2 h / dt about axis.
    Quaternion d = conjugate(a.q_IB) * b.q_IB;
    if (d.w < 0) d = {-d.w, -d.x, -d.y, -d.z};
    const double s = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    const double angle = 2 * std::atan2(s, d.w);
    *rate_B = s > 0 ? (angle / dt / s) * Vec3{d.x, d.y, d.z} : Vec3{0, 0, 0};
  }
  return matrix_of(slerp(a.q_IB, b.q_IB, tau));
}

bool AttitudeEphemeris::covers(double t0, double t1) const {
  return t0 >= records_.front().t_s && t1 <= records_.back().t_s;
}

namespace {
Mat3 from_erfa(double m[3][3]) {  // ERFA's r[i][j], row i: the matrix taking v to r v
  Mat3 out;
  for (int j = 0; j < 3; ++j) out.col[j] = {m[0][j], m[1][j], m[2][j]};
  return out;
}
}  // namespace

Mat3 eme2000_to_I(double days) {
  double rb[3][3], rp[3][3], rbp[3][3];
  eraBp06(kJ2000JulianDate, days, rb, rp, rbp);
  return from_erfa(rp);
}

Mat3 gcrf_to_I(double days) {
  double rbp[3][3];
  eraPmat06(kJ2000JulianDate, days, rbp);
  return from_erfa(rbp);
}

double tai_minus_utc_s(double days) {
  int year, month, day;
  double fraction, delta;
  eraJd2cal(kJ2000JulianDate, days, &year, &month, &day, &fraction);
  if (eraDat(year, month, day, fraction, &delta) < 0) return 37.0;
  return delta;
}

}  // namespace stplace
