#pragma once
// Holds one fixed pose (setup.controller.pose.angles_rad by servo name; servos not named hold 0);
// the servo PID of the simulator does the rest (§3.4.3.1). No genes.
#include <memory>
#include <span>
#include <string>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/controllers/controller.h"

namespace simloid {

// Fails when the pose names a servo the robot lacks or an angle is not finite.
Result<std::unique_ptr<Controller>> CreatePoseController(const PoseParams& params,
                                                         std::span<const std::string> servo_names);

}  // namespace simloid
