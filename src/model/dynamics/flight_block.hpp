#pragma once
// The flight's block form (flight_block.cpp; docs/performance.md, "History build"): the
// attitude-independent geometry of PhaseStepper::kAnchorEvery consecutive steps of a
// circular orbit, computed together in loops over independent steps that the compiler
// vectorises, and the small inline formulas the block form and the step-by-step form
// (flight.cpp) share, so that both give the same bits. Private to the model layer.
#include <cmath>
#include <cstddef>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/vec3.hpp"

namespace stplace {

// The attitude-independent part of kAnchorEvery consecutive steps, structure of arrays.
struct GeometryBlock {
  static constexpr std::size_t n = PhaseStepper::kAnchorEvery;
  // In: the stepped angles' cosines and sines (PhaseStepper::block).
  alignas(64) double cL[n], sL[n], cg[n], sg[n], cO[n], sO[n], cu[n], su[n];
  // Out: t (s after the epoch), days since J2000, r and v in I (m, m/s), the unit Sun in I,
  // 1/|r| (1/m), the visible fraction of the Sun, dcm_IL by columns (m[3 c + i]: column c,
  // component i) and the unit Sun in L.
  alignas(64) double t_s[n], days[n], rx[n], ry[n], rz[n], vx[n], vy[n], vz[n];
  alignas(64) double sx[n], sy[n], sz[n], inv_r[n], fraction[n];
  alignas(64) double m[9][n];
  alignas(64) double lx[n], ly[n], lz[n];
  // The fast form's attitude (Flight::fly_block_into): 1 where the imaging test passes,
  // 1 where the step points the Sun, dcm_LB by columns (as m), the Moon's geocentric position in I
  // (m) and illuminated fraction.
  alignas(64) double zone[n], sun_pointing[n];
  alignas(64) double lb[9][n];
  alignas(64) double mx[n], my[n], mz[n], mk[n];
  // With the body rate: the orbit rate |r x v| / |r|^2 (rad/s) and the body rate in B.
  alignas(64) double orbit_rate[n], wx[n], wy[n], wz[n];
  // With yaw steering: cos and sin of the yaw-steered frame's angle (yaw_steering_cs).
  alignas(64) double yc[n], ys[n];
};

namespace detail {

// Column j of a block's 3x3 matrices (m or lb), and the store of one.
[[gnu::always_inline]] inline Mat3 block_matrix(const double (&m)[9][GeometryBlock::n],
                                                std::size_t j) {
  Mat3 a;
  for (int col = 0; col < 3; ++col)
    a.col[col] = {m[3 * col][j], m[3 * col + 1][j], m[3 * col + 2][j]};
  return a;
}
[[gnu::always_inline]] inline void store_block_matrix(double (&m)[9][GeometryBlock::n],
                                                      std::size_t j, const Mat3& a) {
  for (int col = 0; col < 3; ++col) {
    m[3 * col][j] = a.col[col].x;
    m[3 * col + 1][j] = a.col[col].y;
    m[3 * col + 2][j] = a.col[col].z;
  }
}

// The Moon behind the solid Earth (no atmosphere): angle(d, nadir) < rho, sin rho = R_E / |r|:
// cos(angle) > cos rho, squared for angles under 90 deg, without a root. d: from the
// satellite to the Moon (m), r_hat: the satellite's unit position. & and |, not && and ||,
// so that the block's vector loop has no branch (the same values).
[[gnu::always_inline]] inline bool moon_behind_earth(Vec3 d, Vec3 r_hat, double sin_rho) {
  const double to_nadir = -dot(d, r_hat);
  return (sin_rho >= 1.0) |
         ((to_nadir > 0.0) & (to_nadir * to_nadir > (1.0 - sin_rho * sin_rho) * dot(d, d)));
}

// The orbit rate |r x v| / |r|^2 (rad/s): how fast L turns; r in m, v in m/s, inv_r 1/m.
[[gnu::always_inline]] inline double orbit_rate_rad_s(Vec3 r, Vec3 v, double inv_r) {
  return norm(cross(r, v)) * inv_r * inv_r;
}

// 1 / |(x, y, z)| in single precision: the kernels read the Moon in floats, so its root and
// division are taken in floats too (the per-step form, the tile pass and the block pass).
[[gnu::always_inline]] inline float inverse_norm(float x, float y, float z) {
  return 1.0f / std::sqrt(x * x + y * y + z * z);
}

}  // namespace detail
}  // namespace stplace
