#pragma once
// The servo names of a URDF in servo order, without building the robot: what a genome layout
// needs of the robot, for the master, which links no robot model or simulator. The order is the
// full parser's (worker/robot/robot_model.h): the revolute joints in file order.
//
// Only what that order depends on is checked (the root element, each joint's name and type);
// the worker's full parser checks the rest of the model when it builds the world, so a URDF
// this reader accepts may still be refused there, never read in another order.
#include <string>
#include <vector>

#include "common/status.h"

namespace simloid {

// `origin` names the text in errors ("FILE:LINE: <joint name="x">: what was expected").
Result<std::vector<std::string>> ParseServoNames(const std::string& urdf_text,
                                                 const std::string& origin);
Result<std::vector<std::string>> LoadServoNames(const std::string& urdf_path);

// For setup.robot.model: content by hash, as sent with the setup (common/setup_files.h), or a
// path on this machine (ResolveModelPath), as worker/robot/setup_model.h reads it.
Result<std::vector<std::string>> ServoNamesForModel(const std::string& model);

}  // namespace simloid
