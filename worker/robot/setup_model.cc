#include "worker/robot/setup_model.h"

#include "common/setup_files.h"
#include "common/setup_loader.h"

namespace simloid::sim {

Result<std::shared_ptr<const RobotModel>> LoadSetupRobotModel(const std::string& model) {
  if (model.empty()) return MakeError("robot.model: expected the path of a URDF file");
  if (!IsFileRef(model)) return LoadRobotModel(ResolveModelPath(model));
  auto text = ReadSetupFile(model, "robot.model");
  if (!text) return text.error();
  // Messages name the field and a hash prefix: the file's path was on the master's machine.
  return ParseRobotModel(*text, "robot.model " + model.substr(0, 19));
}

}  // namespace simloid::sim
