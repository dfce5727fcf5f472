#pragma once
// Where the Sun is in body axes over the flight (docs/model.md, "The Sun in body axes"):
// per attitude mode and over all sunlit time, its mean direction and the fraction of
// sunlit time it lies on each side of the body (+-X_B, +-Y_B, +-Z_B). What `check` and
// the report say first: which face is the Sun side and which the cold side, the fact that
// decides where heads and radiators can go.
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "stplace/model/dynamics/attitude.hpp"
#include "stplace/model/vec3.hpp"
#include "stplace/simulation/execution.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {

/// The six faces of the body, in this order: +X_B, -X_B, +Y_B, -Y_B, +Z_B, -Z_B.
inline constexpr int kFaces = 6;
/// "+X_B" .. "-Z_B".
std::string_view face_name(int face);
/// The face's outward normal, body axes, unit.
Vec3 face_normal(int face);

/// Sunlit steps (the Sun not in the umbra) and where the Sun was in them.
struct SunTally {
  std::size_t sunlit_steps = 0;
  Vec3 sum_B;                              ///< the sum of the unit Sun directions, body axes
  Vec3 nadir_sum_B;                        ///< the sum of the unit nadir directions
  std::array<std::size_t, kFaces> lit{};   ///< steps with S_B . n_face > 0
  std::vector<std::size_t> above;          ///< per direction asked: steps with S_B . d > 0

  /// The mean Sun direction, unit (zero when the Sun never shone or cancels out).
  Vec3 mean_B() const;
  /// The fraction of sunlit steps with the Sun on `face`'s side (0 without any).
  double lit_fraction(int face) const;
  /// The fraction of sunlit steps with the Sun above direction d's horizon.
  double above_fraction(std::size_t direction) const;
  void add(const SunTally& other);
};

struct SunInBody {
  std::array<SunTally, 4> by_mode;  ///< indexed by AttitudeMode
  SunTally all;                     ///< every sunlit step, whatever the mode
  std::size_t replications = 0;     ///< flown (all of the problem's, or the first ones)
  std::size_t steps = 0;            ///< flown in all, sunlit or not
  /// The face the Sun lies on for the largest fraction of sunlit time (the lower index
  /// on a tie): for an Earth-pointing spacecraft its zenith face.
  int sun_face() const;
  /// The face nearest the mean nadir of the Earth-pointing modes (the Earth face; not
  /// Sun pointing's) and the one opposite (the zenith face); the other four are the side
  /// faces.
  int earth_face() const;
  /// The Sun side of a head or a radiator: of the two side axes, the one whose faces the
  /// Sun favours most unequally, its more lit face; the cold side is the face opposite.
  int side_sun_face() const;
  int cold_face() const;
};

/// A mounting whose Sun was tallied: a tracker's or radiator's region centre (its
/// deepest point) or its fixed axis, and what its key path and name are.
struct MountingSun {
  std::string key;   ///< "trackers.0", "devices.1"
  std::string name;  ///< the tracker's or device's name
  Vec3 direction_B;  ///< unit, body axes
  bool region = false;           ///< the direction is its region's centre (else its axis)
  double sun_above_fraction = 0; ///< of sunlit time, the Sun above the direction's horizon
  /// The same fraction for the direction mirrored across the plane between the side Sun
  /// face and the cold face (the mounting moved to the other side).
  double mirrored_sun_above_fraction = 0;
  /// It leans towards the side Sun face (by more than about 12 deg) while the Sun lies on
  /// that face's side 25 points of sunlit time more than on the cold face's.
  bool on_sun_side = false;
};

/// The Sun in body axes and the mountings seen against it: `check`'s and the report's.
struct SunSides {
  SunInBody sun;
  std::vector<MountingSun> mountings;
};

/// Flies the problem's replications (at most `max_steps` steps in all: the first
/// replications, or the first max_steps of the first) on run.threads threads and tallies
/// the Sun in body axes per mode, and above the horizon of each of `directions` (body,
/// unit). Deterministic: integer counts and per-replication sums added in order.
SunInBody sun_in_body(const SimulationSetup& setup, const ExecutionContext& run,
                      const std::vector<Vec3>& directions = {},
                      std::size_t max_steps = 2000000);

}  // namespace stplace
