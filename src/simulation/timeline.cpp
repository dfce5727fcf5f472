#include "stplace/simulation/timeline.hpp"

#include <cstdint>
#include <utility>

#include "stplace/model/dynamics/orbit.hpp"
#include "stplace/model/kernels/devices.hpp"

namespace stplace {
namespace {

// The setup the timeline flies: `setup`, with the body rate on when it slews.
SimulationSetup timeline_setup(const SimulationSetup& setup) {
  SimulationSetup flown = setup;
  flown.body_rate = flown.body_rate || flown.attitude.slew.has_value();
  return flown;
}

}  // namespace

Timeline::Timeline(const SimulationSetup& setup, std::vector<Tracker> trackers,
                   std::vector<Device> devices)
    : setup_(timeline_setup(setup)),
      trackers_(std::move(trackers)),
      devices_(std::move(devices)),
      flight_(setup_, 0),
      verdicts_(trackers_, setup_),
      one_(allocate_history(1, setup_)) {
  if (setup_.accuracy) knowledge_.emplace(trackers_, *setup_.accuracy);
  step_.views.resize(trackers_.size());
  step_.devices.resize(devices_.size());
}

const TimelineStep& Timeline::next() {
  TimelineStep& out = step_;
  flight_.next(out.flight);
  const FlightStep& s = out.flight;
  if (!devices_.empty()) record_step(one_, 0, s, setup_);
  out.trackers = verdicts_.next(s);
  out.dcm_IB = multiply(dcm_IL(s.state_I), s.dcm_LB);  // C_IB = C_IL C_LB
  const bool moon = setup_.moon.enabled;
  const double distance_m = norm(s.state_I.r_m);
  const Vec3 moon_B =
      moon ? normalized(apply_transpose(out.dcm_IB, s.moon_I - s.state_I.r_m)) : Vec3{};
  for (std::size_t t = 0; t < trackers_.size(); ++t) {
    const Tracker& tr = trackers_[t];
    const Vec3 b = tr.boresight_B;
    const double rho =
        angular_radius(setup_.constants.earth_radius_m + tr.atmosphere_m, distance_m);
    out.views[t] = {angle_between(b, s.sun_B), angle_between(b, s.nadir_B) - rho,
                    moon ? angle_between(b, moon_B) : 0.0};
  }
  for (std::size_t d = 0; d < devices_.size(); ++d)
    out.devices[d] = device_step(one_, 0, devices_[d], setup_.constants.earth_radius_m);
  if (knowledge_) {
    std::uint32_t set = 0;
    for (std::size_t t = 0; t < out.trackers.size(); ++t)
      set |= std::uint32_t{out.trackers[t].sky} << t;
    out.knowledge = knowledge_->knowledge(set);
  }
  return out;
}

}  // namespace stplace
