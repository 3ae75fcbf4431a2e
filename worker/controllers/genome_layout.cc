// Genome layouts by setup: they need the robot's URDF (simloid_robot), never ODE.
#include "worker/controllers/genome_layout.h"

#include "common/genome_file.h"
#include "common/setup_loader.h"
#include "worker/controllers/controller_registry.h"
#include "worker/robot/robot_model.h"
#include "worker/robot/setup_model.h"

namespace simloid {

Result<std::vector<std::string>> ServoNamesForSetup(const Setup& setup) {
  const std::string& model = setup.robot().model();
  if (model.empty()) return MakeError("robot.model: expected the path of a URDF file");
  auto robot = sim::LoadSetupRobotModel(model);
  if (!robot.ok()) return robot.error();
  std::vector<std::string> names;
  for (const sim::Servo& s : (*robot)->servos()) names.push_back(s.name);
  return names;
}

Result<std::vector<Gene>> GenomeLayoutForSetup(const Setup& setup) {
  auto names = ServoNamesForSetup(setup);
  if (!names.ok()) return names.error();
  return DescribeGenome(setup, *names);
}

Result<std::vector<double>> LiftGenome(const Setup& to, uint32_t from_harmonics,
                                       std::span<const double> genome) {
  auto names = ServoNamesForSetup(to);
  if (!names.ok()) return names.error();
  return LiftGenome(to, from_harmonics, genome, *names);
}

Result<std::vector<double>> ReadGenomeForLayout(std::span<const Gene> layout,
                                                const std::string& controller_type,
                                                const std::string& path) {
  std::vector<double> genome;
  if (path.empty()) {
    for (const Gene& g : layout) genome.push_back(g.init);
    return genome;
  }
  auto read = ReadGenomeFile(path);
  if (!read.ok()) return read.error();
  if (read->size() != layout.size()) {
    return MakeError(path + ": expected " + std::to_string(layout.size()) +
                     " genes for controller '" + controller_type + "', got " +
                     std::to_string(read->size()));
  }
  return std::move(*read);
}

Result<std::vector<double>> ReadGenomeForSetup(const Setup& setup, const std::string& path) {
  auto layout = GenomeLayoutForSetup(setup);
  if (!layout) return layout.error();
  return ReadGenomeForLayout(*layout, setup.controller().type(), path);
}

}  // namespace simloid
