#pragma once
// Motion export for the real robot (§5.2): record a controller's target trajectories at a
// configurable time resolution, optionally cut one full-step period into a cyclic structure,
// quantize to AX-12 steps, and write them as a keyframe motion (plays back in the keyframe
// controller) or as a RoboPlus Motion (.mtn) file (docs/reference/bioloid.md §3).
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "worker/controllers/controller.h"
#include "worker/controllers/keyframes.h"

namespace simloid {

// Builds a fresh controller each call: recording restarts time at 0 and stateful controllers
// (the neural net) must see their times in increasing order.
using ControllerMaker = std::function<Result<std::unique_ptr<Controller>>()>;

struct RecordOptions {
  double hz = 10;       // keyframes per second (§5.2: 10 Hz)
  double seconds = 25;  // span recorded without `period`; with it, the span searched for one
  bool period = false;  // extract one full-step period as a loop
  // Full-step period when known (sine: 1/f); otherwise estimated from the trajectory.
  std::optional<double> period_seconds;
  // Per servo [lower, upper] joint stops to clip targets to before quantizing; empty = none.
  std::vector<std::pair<double, double>> limits;
};

// Without `period`: keyframes at t = k / hz for k = 0..floor(seconds * hz), each followed by a
// transition of 1/hz to the next; the last is held. With `period` of length T: n = round(T * hz)
// (at least 2) keyframes at t0 + i T/n joined into a loop of transitions of T/n, where t0 = 0 for a
// known period and the first upward crossing after the first half of `seconds` for an estimated
// one. Every angle is clipped to `limits` and quantized to the AX-12 step.
Result<KeyframeMotion> RecordKeyframes(const ControllerMaker& make,
                                       std::span<const std::string> servo_names,
                                       const RecordOptions& options);

// Period of a trajectory from the servo that moves most in the second half of [0, seconds]:
// mean spacing of upward crossings of its mean, sampled every `dt` (interpolated between
// samples). Also returns the first such crossing's time. Error when fewer than 3 crossings.
Result<std::pair<double, double>> EstimatePeriod(const ControllerMaker& make, size_t num_servos,
                                                 double seconds, double dt);

// Direction of each servo's AX-12 units relative to the simulator's angle: +1 = units grow with
// the angle. Default: -1 for l_ servos, +1 for all others. In the simulator equal angles on a
// pair are mirror images, while Robotis' Type A motion files hold mirror poses as
// u_left + u_right ≈ 1023 (bioloid.md §3.2, the Bow page), i.e. the two sides count in opposite
// directions. Which side matches the simulator's sign is an assumption no source settles;
// `evo-worker export-keyframes --invert SERVO` flips single servos.
std::vector<int> DefaultMtnDirections(std::span<const std::string> servo_names);

struct MtnOptions {
  // Time of the first step, from wherever the robot stands to the motion's first keyframe
  // (the simulator's init phase plays the same role).
  double intro_seconds = 1.0;
  std::vector<int> directions;  // per servo (servo order); empty = DefaultMtnDirections
};

struct MtnFile {
  std::string text;
  std::vector<std::string> warnings;  // e.g. step times clamped to 0.072 s
  int pages_used = 0;
  int steps = 0;
};

// RoboPlus Motion text: 255 pages, <= 7 steps per page chained by `next` (a loop's last page
// points back at the loop's first page), 26 position columns for IDs 0..25, servo i of
// `servo_names` as ID i + 1 (so the waist, 19th, is ID 19), 512 and enable=0 for unused IDs;
// step times quantized to 0.008 s and clamped to 0.072..2.04 s, with cumulative rounding so a
// long motion keeps its overall timing; pauses 0.
Result<MtnFile> FormatMtn(const KeyframeMotion& motion, std::span<const std::string> servo_names,
                          const MtnOptions& options);

}  // namespace simloid
