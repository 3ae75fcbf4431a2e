#pragma once
// Genome layouts by setup alone: what the master needs from the controllers (the genes to evolve
// and how to carry a genome into a larger layout), without the controller factory. The servo
// names come from the setup's URDF (simloid_robot); nothing here touches the simulator.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/gene.h"
#include "common/status.h"
#include "proto/setup.pb.h"

namespace simloid {

// The robot's servo names in servo order, from the URDF named by setup.robot.model (a relative
// path is tried as given, then in ModelsDirectory()). An Error when the model cannot be loaded:
// there is no built-in fallback, because a layout for the wrong robot is worse than none.
Result<std::vector<std::string>> ServoNamesForSetup(const Setup& setup);

// DescribeGenome / LiftGenome (controller_registry.h) for the robot of setup.robot.model.
Result<std::vector<Gene>> GenomeLayoutForSetup(const Setup& setup);
Result<std::vector<double>> LiftGenome(const Setup& to, uint32_t from_harmonics,
                                       std::span<const double> genome);

// The genome a command plays: the genome file at `path`, or the controller's initial values
// when `path` is empty. A file whose size does not fit the layout is an Error naming the file,
// the controller and both sizes, before any controller or world is built.
Result<std::vector<double>> ReadGenomeForLayout(std::span<const Gene> layout,
                                                const std::string& controller_type,
                                                const std::string& path);
// The same for the controller and robot of `setup`.
Result<std::vector<double>> ReadGenomeForSetup(const Setup& setup, const std::string& path);

}  // namespace simloid
