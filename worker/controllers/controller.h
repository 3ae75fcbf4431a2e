#pragma once
// The seam between motion generators and the simulated robot. A controller turns a genome into
// target joint angles over time (chapter 4); the servo model (worker/sim) tracks those targets.
//
// Thread rules: one instance per episode, used from one thread. Instances are built by
// CreateController (controller_registry.h) from a validated setup, so none is half-built.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/gene.h"

namespace simloid {

// What a controller may sense, refreshed by the episode runner before every Compute call.
struct ControllerInputs {
  // Seconds since the controller phase began (the init phase is not counted).
  double time = 0;
  // Present positions as the real robot reports them (quantized), in servo order.
  std::span<const double> servo_positions_rad;
  // Acceleration boards, 2 axes each, -1..1 where 1.0 = 11.72 m/s^2 (table 3.1).
  std::span<const double> accelerometers;
  bool left_foot_contact = false;
  bool right_foot_contact = false;
  // The pelvis's turn since t = 0 of the episode (before the init phase), counterclockwise
  // positive, in radians (0 unless the controller reads_heading()): a yaw-rate gyro's readings
  // (with a randomized world's bias and noise) summed over the physics steps, as a robot's firmware
  // would integrate them from standing.
  double heading_rad = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;

  // Seconds of simulated time between Compute calls; 0 = every physics step. The runner holds
  // the last targets in between (the neural net updates at 20 Hz, §4.3.5).
  virtual double update_period_seconds() const { return 0.0; }

  // Whether Compute reads ControllerInputs::heading_rad. The runner integrates the gyro every
  // physics step only for a controller that does; for the others heading_rad stays 0.
  virtual bool reads_heading() const { return false; }

  // Writes one target angle (radians, before clamping to joint limits) per servo, in servo
  // order. REQUIRES: targets.size() == number of servos the controller was built for.
  // Called with time = 0 first, which defines the starting pose the init phase blends to.
  virtual void Compute(const ControllerInputs& inputs, std::span<double> targets) = 0;
};

}  // namespace simloid
