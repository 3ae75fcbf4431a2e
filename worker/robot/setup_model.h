#pragma once
// The robot a setup's robot.model names, wherever the setup came from.
#include <memory>
#include <string>

#include "common/status.h"
#include "worker/robot/robot_model.h"

namespace simloid::sim {

// Content by hash, as sent with the setup (common/setup_files.h), or a path on this machine
// (ResolveModelPath) for setups loaded from a local file.
Result<std::shared_ptr<const RobotModel>> LoadSetupRobotModel(const std::string& model);

}  // namespace simloid::sim
