// The reference path (docs/model.md, as written there): every step flown in the plain form
// (direct trigonometry, double precision) and every tracker tested by angles, one at a
// time, with no cached history; evaluate --reference and the tests compare the fast paths
// with it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "simulation/counts.hpp"
#include "stplace/model/environment/stars.hpp"
#include "stplace/model/kernels/devices.hpp"
#include "stplace/simulation/parallel.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {
namespace {

using detail::ReplicationCounts;

// The tracker test of docs/model.md sections 7, 11 and 12 as written there: angles in double
// precision (atan2, not cosines), the limb point nearest the boresight from its
// tangent-point formula, the Moon from the exact series (the flight's plain form).
struct Verdict {
  bool blinded, blocked, moon;
};

Verdict reference_test(const Tracker& tr, const FlightStep& s, bool sun_can_blind, double R_E) {
  const Vec3 e = tr.boresight_B, n = s.nadir_B;
  const double distance_m = norm(s.state_I.r_m);
  Verdict v{};
  v.blinded = sun_can_blind && angle_between(e, s.sun_B) <= tr.sun_exclusion_rad;
  const double R_a = R_E + tr.atmosphere_m;
  const double rho_E = angular_radius(R_a, distance_m);
  const Vec3 across = e - dot(e, n) * n;
  bool lit = true;  // at nadir or zenith the limb counts as lit
  if (norm(across) >= 1e-12) {
    const double d = std::sqrt(std::max(0.0, distance_m * distance_m - R_a * R_a));
    const Vec3 P = -R_a * n + d * normalized(across);
    lit = dot(P, s.sun_B) > 0;
  }
  v.blocked =
      angle_between(e, n) < rho_E + (lit ? tr.earth_exclusion_rad : tr.dark_exclusion_rad());
  v.moon = tr.moon_exclusion_rad && !s.moon_hidden &&
           s.moon_illumination >= tr.moon_min_illumination &&
           angle_between(e, s.moon_B) <= *tr.moon_exclusion_rad;
  return v;
}

// The structure in the tracker's field at step s: the fixed mesh at every step, or a part
// at the tabulated angle nearest its drive angle (docs/model.md 20 allows the table).
bool obstructed_by_structure(const Tracker& tr, const SimulationSetup& setup, const FlightStep& s) {
  if (tr.obstructed) return true;
  if (!tr.part_blocked) return false;
  for (std::size_t p = 0; p < setup.parts.size(); ++p)
    if ((*tr.part_blocked)[p].at_angle[setup.parts[p].table_index(s.part_angle_rad[p])])
      return true;
  return false;
}

// docs/model.md 21 as written: every star of the catalogue to the limit tested, with the
// star's direction turned into the frame of the flight (no index, no memo).
int stars_in_field(const Tracker& tr, const FlightStep& s) {
  const StarField& field = *tr.stars->field;
  const Mat3& c = s.dcm_JB;
  const Vec3 e_J =
      tr.boresight_B.x * c.col[0] + tr.boresight_B.y * c.col[1] + tr.boresight_B.z * c.col[2];
  const double cos_half = std::cos(field.half_angle_rad());
  int n = 0;
  for (const CatalogueStar& star : field.kept()) {
    const Vec3 u{std::cos(star.dec_rad) * std::cos(star.ra_rad),
                 std::cos(star.dec_rad) * std::sin(star.ra_rad), std::sin(star.dec_rad)};
    n += dot(e_J, u) / norm(e_J) >= cos_half;
  }
  return n;
}

}  // namespace

Evaluation evaluate_placement_reference(const SimulationSetup& setup,
                                        const std::vector<Tracker>& trackers,
                                        const std::vector<ObjectiveTerm>& objective, int threads,
                                        const std::vector<Device>& devices) {
  const std::size_t R = setup.replications, K = setup.steps(), T = trackers.size();
  const double R_E = setup.constants.earth_radius_m;
  const bool sets = detail::needs_sets(setup, Detail::breakdown, objective);
  std::vector<ReplicationCounts> per_replication(R);
  parallel_for(R, threads, [&](std::size_t r, std::size_t) {
    ReplicationCounts out;
    out.trackers.resize(T);
    out.by_mode.resize(T);
    std::vector<std::vector<std::uint8_t>> sky(T, std::vector<std::uint8_t>(K));
    Flight flight(setup, r, /*direct_trigonometry=*/true);
    FlightStep s;
    // docs/model.md 14 as written: a tracker delivers at k when it saw sky within its rate
    // limit at k and at the c steps before (those before step 0 count as good); one whose
    // field of view the structure obstructs never does (section 16).
    std::vector<std::uint64_t> good_run(T);
    for (std::size_t t = 0; t < T; ++t)
      good_run[t] = reacquisition_steps(trackers[t], setup.step_s);
    std::vector<DeviceCounter> device_counters;
    for (const Device& d : devices) device_counters.emplace_back(d, R_E);
    for (std::size_t k = 0; k < K; ++k) {
      flight.next(s);
      for (std::size_t d = 0; d < devices.size(); ++d)
        device_counters[d].add_step(device_step_reference(s, setup, devices[d]), s.mode);
      const auto m = static_cast<std::size_t>(s.mode);
      const bool sun_can_blind = !s.eclipse || setup.sun_blinding_in_eclipse;
      for (std::size_t t = 0; t < T; ++t) {
        const Verdict v = reference_test(trackers[t], s, sun_can_blind, R_E);
        bool clear = !v.blinded && !v.blocked && !v.moon;
        // docs/model.md 16 and 20: the fixed mesh, or a moving part at its drive angle.
        const bool structure = obstructed_by_structure(trackers[t], setup, s);
        out.trackers[t].structure += structure;
        bool poor = false;  // docs/model.md 21
        if (trackers[t].stars) {
          const int n = stars_in_field(trackers[t], s);
          poor = n < trackers[t].stars->min_stars;
          out.trackers[t].star_poor += poor;
          out.trackers[t].star_sum += static_cast<std::uint64_t>(n);
          out.trackers[t].star_min =
              std::min(out.trackers[t].star_min, static_cast<std::uint32_t>(n));
        }
        if (trackers[t].has_delivery_rule()) {
          const Tracker& tr = trackers[t];
          const bool within = !tr.max_rate_rad_s || norm(s.rate_B) <= *tr.max_rate_rad_s;
          out.trackers[t].rate += !within;
          const std::uint64_t c = reacquisition_steps(tr, setup.step_s);
          good_run[t] =
              clear && within && !structure && !poor ? std::min(good_run[t] + 1, c + 1) : 0;
          clear = good_run[t] > c;
        }
        sky[t][k] = clear;
        out.trackers[t].sky += clear;
        out.trackers[t].sun += v.blinded;
        out.trackers[t].earth += v.blocked;
        out.trackers[t].moon += v.moon;
        ModeCounts& mc = out.by_mode[t];
        ++mc.steps[m];
        mc.sky[m] += clear;
        mc.sun[m] += v.blinded;
        mc.earth[m] += v.blocked;
        mc.moon[m] += v.moon;
        mc.slewing[m] += s.slewing;
        mc.structure[m] += structure;
        mc.star_poor[m] += poor;
      }
    }
    std::vector<const std::uint8_t*> rows;
    for (const auto& row : sky) rows.push_back(row.data());
    out.joint = joint_counts(rows, K, sets);
    for (const DeviceCounter& d : device_counters) out.devices.push_back(d.result());
    per_replication[r] = std::move(out);
  });
  return detail::finish(per_replication, setup, trackers, objective, sets);
}

}  // namespace stplace
