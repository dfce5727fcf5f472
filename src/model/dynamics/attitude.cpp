#include "stplace/model/dynamics/attitude.hpp"

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stplace {
namespace {

Eigen::Vector3d to_eigen(Vec3 v) {
  return {v.x, v.y, v.z};
}
Vec3 vec_from_eigen(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

Mat3 from_eigen(const Eigen::Matrix3d& m) {
  Mat3 out;
  for (int j = 0; j < 3; ++j) out.col[j] = vec_from_eigen(m.col(j));
  return out;
}

// The triad (u, u x w, u x (u x w)) normalised, as the columns of a matrix.
Eigen::Matrix3d triad(const Eigen::Vector3d& u, const Eigen::Vector3d& w) {
  const Eigen::Vector3d a = u.normalized();
  const Eigen::Vector3d b = a.cross(w).normalized();
  Eigen::Matrix3d m;
  m.col(0) = a;
  m.col(1) = b;
  m.col(2) = a.cross(b);  // = a x (a x w) normalised, since a and b are unit and orthogonal
  return m;
}

}  // namespace

std::string_view mode_name(AttitudeMode mode) {
  switch (mode) {
    case AttitudeMode::imaging:
      return "imaging";
    case AttitudeMode::eclipse:
      return "eclipse";
    case AttitudeMode::sun_pointing:
      return "sun_pointing";
    case AttitudeMode::nadir:
      return "nadir";
  }
  return "nadir";
}

Mat3 dcm_LB_imaging(double pitch, double roll) {
  const double ct = std::cos(pitch), st = std::sin(pitch);
  const double cg = std::cos(roll), sg = std::sin(roll);
  Eigen::Matrix3d ry, rx;
  ry << ct, 0, st, 0, 1, 0, -st, 0, ct;
  rx << 1, 0, 0, 0, cg, -sg, 0, sg, cg;
  return from_eigen(Eigen::Matrix3d(ry * rx));
}

Mat3 sun_pointing_body_triad(Vec3 panel_normal_B, Vec3 secondary_B) {
  return from_eigen(triad(to_eigen(panel_normal_B), to_eigen(secondary_B)));
}

Mat3 dcm_LB_sun_pointing(Vec3 sun_L, Vec3 panel_normal_B, Vec3 secondary_B) {
  return dcm_LB_sun_pointing(sun_L, sun_pointing_body_triad(panel_normal_B, secondary_B));
}

}  // namespace stplace
