#pragma once
// Replication 0 step by step, as `timeline` reports it (docs/problem-files.md, `timeline`):
// the flight's state and mode, each tracker's verdict exactly as evaluate decides it, each
// tracker's angles to the Sun, the Earth limb and the Moon, the attitude, each device's step
// and the delivering trackers' attitude knowledge. The data the timeline's CSV, its JSON,
// its strip and its CCSDS replay files are written from (src/output); nothing here formats.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "stplace/model/dynamics/flight.hpp"
#include "stplace/model/kernels/delivery.hpp"
#include "stplace/model/sensors/accuracy.hpp"
#include "stplace/model/sensors/device.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/simulation/simulation.hpp"

namespace stplace {

/// One step of the timeline.
struct TimelineStep {
  FlightStep flight;  ///< the flight's step (body rate included when the problem slews)
  /// Each tracker's verdict: delivering, the cause when it does not, over its rate limit.
  std::vector<StepVerdicts::Verdict> trackers;
  /// Each tracker's angles, rad: to the Sun, above the Earth limb (its atmosphere included;
  /// negative inside the disc), to the Moon (0 without the Moon).
  struct View {
    double sun_rad = 0, limb_rad = 0, moon_rad = 0;
  };
  std::vector<View> views;
  Mat3 dcm_IB;                            ///< the attitude: body axes in I (dcm_IL dcm_LB)
  std::vector<DeviceStep> devices;        ///< each device's step, as evaluate decides it
  std::optional<SetKnowledge> knowledge;  ///< the delivering trackers' (with `accuracy`)
};

/// A stretch of replication 0 during which something held, as an access report lists it:
/// a head blinded by one cause or without a measurement at all (an outage), fewer than m
/// heads delivering, a radiator in the Sun, a relay antenna without a link.
struct TimelineInterval {
  std::string subject;  ///< "ST1", "heads", "RAD1"
  std::string cause;    ///< "sun", "earth", "moon", "no measurement", "outage", "fewer than 2", ...
  std::size_t first_step = 0, steps = 0;
  double start_s = 0, end_s = 0;  ///< s after the epoch; end = start + steps x step
  double duration_s() const { return end_s - start_s; }
};

class Timeline {
 public:
  /// Replication 0 of `setup` with these trackers and devices. With slews, the flight's
  /// body rate is computed whatever the trackers need (the timeline reports it).
  Timeline(const SimulationSetup& setup, std::vector<Tracker> trackers,
           std::vector<Device> devices);
  Timeline(const Timeline&) = delete;
  Timeline& operator=(const Timeline&) = delete;

  /// The setup flown (the problem's, with the body rate as above).
  const SimulationSetup& setup() const { return setup_; }
  std::size_t steps() const { return setup_.steps(); }
  /// The next step; call at most steps() times. The reference stays valid until the next call.
  const TimelineStep& next();

 private:
  SimulationSetup setup_;
  std::vector<Tracker> trackers_;
  std::vector<Device> devices_;
  Flight flight_;
  StepVerdicts verdicts_;
  AttitudeHistory one_;  ///< the devices' step, as evaluate decides it
  std::optional<KnowledgeModel> knowledge_;
  TimelineStep step_;
};

}  // namespace stplace
