#pragma once
// Attitude knowledge from the trackers that deliver (docs/model.md section 15).
//
// A tracker with boresight e and 1-sigma noise sc across it, sr about it measures
// the attitude with information matrix J = (I - e e^T) / sc^2 + e e^T / sr^2 in body
// axes. The trackers delivering at a step, the set V, fuse to the covariance
// P_V = (sum J_i)^-1: 1-sigma sqrt(P_jj) about body axis j and sqrt(lambda_max(P_V))
// in the worst direction. P_V depends on V alone, so a mission's knowledge follows
// from how many steps it spends in each set: a histogram, not a matrix a step.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "stplace/model/vec3.hpp"

namespace stplace {

struct Tracker;  // tracker.hpp, which includes flight.hpp, which includes this

/// A tracker's 1-sigma measurement noise, rad: about any axis across its boresight
/// (cross) and about the boresight itself (roll), which is several times worse.
struct TrackerNoise {
  double cross_rad = 0, roll_rad = 0;
};

/// The most trackers the accuracy measures take: a set is a bit mask of them, and the
/// histogram of sets has 2^T entries (65 536 at 16).
inline constexpr std::size_t kMaxAccuracyTrackers = 16;

/// What the mission needs: sigma_multiple times the 1-sigma error within the limit,
/// in the worst direction (worst_rad) or about each body axis (per_axis_rad); one of
/// the two is set. rad.
struct AccuracyRequirement {
  std::optional<double> worst_rad;
  std::optional<Vec3> per_axis_rad;
  double sigma_multiple = 3;
};

/// The fused knowledge of one set of delivering trackers, 1 sigma, rad. The empty
/// set has no attitude: every error infinite, never met.
struct SetKnowledge {
  double worst_rad = 0;  ///< sqrt(lambda_max(P_V))
  Vec3 axis_rad;         ///< sqrt(P_jj) about body x, y, z
  bool met = false;      ///< the requirement holds with this set
};

/// The knowledge of every set of one placement's trackers, each computed on demand
/// (Eigen's SelfAdjointEigenSolver on the 3 x 3 sum of information matrices).
class KnowledgeModel {
 public:
  /// Throws std::invalid_argument when a tracker has no noise or there are more than
  /// kMaxAccuracyTrackers of them.
  KnowledgeModel(std::span<const Tracker> trackers, const AccuracyRequirement& requirement);
  std::size_t trackers() const { return boresights_.size(); }
  /// Bit t of `set`: trackers[t] delivers.
  SetKnowledge knowledge(std::uint32_t set) const;
  /// The 3 x 3 information matrix of the set, body axes, 1/rad^2, row-major.
  void information(std::uint32_t set, double J[9]) const;

 private:
  std::vector<Vec3> boresights_;
  std::vector<TrackerNoise> noise_;
  AccuracyRequirement requirement_;
};

}  // namespace stplace
