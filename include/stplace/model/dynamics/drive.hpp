#pragma once
// A part that turns on a drive about a body axis (docs/model.md 20): a solar array that
// tracks the Sun, or one held at a fixed angle. Its drive angle at each step depends on the
// attitude alone (the Sun in body axes, the shadow), not on where the trackers are, so the
// flight works it out once a replication and the history keeps it, as the index of the
// nearest angle at which the trackers' obstruction by the part is tabulated.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stplace/model/vec3.hpp"

namespace stplace {

/// Sun-tracking drives are tabulated at this many angles, 360 / 1440 = 0.25 deg apart
/// (the spacing section 20 allows).
inline constexpr std::size_t kDriveTableSize = 1440;

struct PartDrive {
  std::string name;
  Vec3 axis_B{0, 1, 0};      ///< a: the drive axis, unit, body axes
  Vec3 normal0_B{0, 0, -1};  ///< n0: the cells' normal at drive angle 0, unit, perpendicular to a
  /// {"fixed_deg": f}: the angle f always, rad; absent: the law "sun_tracking".
  std::optional<double> fixed_rad;

  /// The angles the part is tabulated at: the fixed angle alone, or kDriveTableSize angles
  /// from 0 by 0.25 deg.
  std::size_t table_size() const { return fixed_rad ? 1 : kDriveTableSize; }
  double table_angle_rad(std::size_t index) const;
  /// The index of the tabulated angle nearest to phi (rad, any value).
  std::uint16_t table_index(double phi_rad) const;
};

/// The sun-tracking angle for the unit Sun direction sun_B (body): with s = S - (S . a) a,
/// phi = atan2((n0 x s) . a, n0 . s), so that the turned normal R(a, phi) n0 points at the
/// Sun's projection; nothing where |s| <= 1e-9 (the Sun along the axis).
std::optional<double> sun_tracking_angle_rad(const PartDrive& drive, Vec3 sun_B);

/// v turned by phi (rad) about the unit axis a, actively (Rodrigues' formula).
Vec3 rotate_about(Vec3 v, Vec3 axis, double phi_rad);

/// A drive's angle step after step through one replication (steps in order): 0 before the
/// first sunlit step; a sun-tracking drive holds its angle in eclipse and where the Sun lies
/// along its axis.
class DriveState {
 public:
  explicit DriveState(const PartDrive& drive) : drive_(&drive), phi_(drive.fixed_rad.value_or(0)) {}
  /// The angle at the next step, rad: sun_B the unit Sun in body axes, eclipse the umbra.
  double next(Vec3 sun_B, bool eclipse) {
    if (drive_->fixed_rad || eclipse) return phi_;
    if (const std::optional<double> phi = sun_tracking_angle_rad(*drive_, sun_B)) phi_ = *phi;
    return phi_;
  }

 private:
  const PartDrive* drive_;
  double phi_;
};

/// A device's ray to the Sun or to a relay tested against the spacecraft's structure at
/// each step (docs/model.md 20, `devices[].position_m`): the problem, which holds the
/// meshes, gives the test; the flight asks it once a step and the history keeps the
/// verdict, which no placement changes.
class RayTest {
 public:
  virtual ~RayTest() = default;
  /// Whether the half-line from the device along the unit direction (body axes) meets the
  /// structure: the fixed mesh, and each part at its drive angle part_angle_rad[p].
  virtual bool blocked(Vec3 direction_B, const std::vector<double>& part_angle_rad) const = 0;
};

/// One ray the flight tests: towards the Sun (relay < 0) or towards relay `relay`
/// (FlightSetup::relays' index).
struct RayWatch {
  std::shared_ptr<const RayTest> test;
  int relay = -1;
};

}  // namespace stplace
