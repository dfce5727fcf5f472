// docs/model.md 15: the fused covariance of a set of trackers, with Eigen (this file only).
#include "stplace/model/sensors/accuracy.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "stplace/model/sensors/tracker.hpp"

namespace stplace {

KnowledgeModel::KnowledgeModel(std::span<const Tracker> trackers,
                               const AccuracyRequirement& requirement)
    : requirement_(requirement) {
  if (trackers.size() > kMaxAccuracyTrackers)
    throw std::invalid_argument("accuracy: " + std::to_string(trackers.size()) +
                                " trackers, at most " + std::to_string(kMaxAccuracyTrackers) +
                                " (the measures count the steps in each of the 2^T sets of "
                                "delivering trackers)");
  if (requirement.worst_rad.has_value() == requirement.per_axis_rad.has_value())
    throw std::invalid_argument(
        "accuracy: the requirement is either the worst direction or per body axis");
  for (const Tracker& t : trackers) {
    if (!t.noise)
      throw std::invalid_argument("accuracy: tracker " + t.name +
                                  " has no noise (noise_cross_arcsec, noise_roll_arcsec)");
    if (!(t.noise->cross_rad > 0) || !(t.noise->roll_rad > 0))
      throw std::invalid_argument("accuracy: tracker " + t.name + " has a noise that is not > 0");
    boresights_.push_back((1.0 / norm(t.boresight_B)) * t.boresight_B);
    noise_.push_back(*t.noise);
  }
}

void KnowledgeModel::information(std::uint32_t set, double J[9]) const {
  for (int i = 0; i < 9; ++i) J[i] = 0;
  for (std::size_t t = 0; t < boresights_.size(); ++t) {
    if (!((set >> t) & 1u)) continue;
    const double e[3] = {boresights_[t].x, boresights_[t].y, boresights_[t].z};
    const double a = 1.0 / (noise_[t].cross_rad * noise_[t].cross_rad);
    const double b = 1.0 / (noise_[t].roll_rad * noise_[t].roll_rad);
    for (int i = 0; i < 3; ++i)  // (I - e e^T) a + e e^T b
      for (int j = 0; j < 3; ++j) J[3 * i + j] += (i == j ? a : 0.0) + (b - a) * e[i] * e[j];
  }
}

SetKnowledge KnowledgeModel::knowledge(std::uint32_t set) const {
  SetKnowledge k;
  if ((set & ((std::uint64_t{1} << boresights_.size()) - 1)) == 0) {
    const double inf = std::numeric_limits<double>::infinity();
    k.worst_rad = inf;
    k.axis_rad = {inf, inf, inf};
    return k;
  }
  double j[9];
  information(set, j);
  const Eigen::Matrix3d J = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(j);
  // P = V diag(1 / lambda) V^T from J's eigen-decomposition: J is symmetric positive
  // definite (every tracker's roll noise is finite), its smallest eigenvalue is P's
  // largest.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(J);
  const Eigen::Vector3d lambda = solver.eigenvalues();  // ascending
  const Eigen::Matrix3d& V = solver.eigenvectors();
  const Eigen::Matrix3d P = V * lambda.cwiseInverse().asDiagonal() * V.transpose();
  k.worst_rad = 1.0 / std::sqrt(lambda(0));
  k.axis_rad = {std::sqrt(P(0, 0)), std::sqrt(P(1, 1)), std::sqrt(P(2, 2))};
  const double m = requirement_.sigma_multiple;
  if (requirement_.worst_rad) {
    k.met = m * k.worst_rad <= *requirement_.worst_rad;
  } else {
    const Vec3 r = *requirement_.per_axis_rad;
    k.met = m * k.axis_rad.x <= r.x && m * k.axis_rad.y <= r.y && m * k.axis_rad.z <= r.z;
  }
  return k;
}

}  // namespace stplace
