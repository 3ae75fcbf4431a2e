#pragma once
// Genome layouts: the genes each controller evolves and how a genome carries into a larger
// layout, as pure functions of the setup and the robot's servo names. The one source of these
// rules: the controllers (worker/controllers) build on them, and the master links them without
// any controller, robot model or simulator.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/gene.h"
#include "common/status.h"
#include "proto/setup.pb.h"

namespace simloid {

// The controller types there are, in registration order; each has a factory in
// worker/controllers/controller_registry.cc.
std::vector<std::string> ControllerTypesWithLayouts();

// Genome layout of setup.controller for a robot with these servos (order as `evo-worker robot`
// prints them). Controllers without genes (pose, keyframe) return an empty layout. Unknown
// controller types are an Error that lists the known ones.
Result<std::vector<Gene>> DescribeGenome(const Setup& setup,
                                         std::span<const std::string> servo_names);

// Incremental evolution (§4.2.3.2): turns a genome made for `to` but with `from_harmonics`
// sine harmonics into a genome for `to`. Sine: N -> M >= N by inserting zeros for the new terms,
// giving exactly the same targets. Other controllers: the genome itself when its size matches
// `to`'s layout, else an Error naming both sizes.
Result<std::vector<double>> LiftGenome(const Setup& to, uint32_t from_harmonics,
                                       std::span<const double> genome,
                                       std::span<const std::string> servo_names);

// The robot's servo names in servo order, from the URDF named by setup.robot.model (a relative
// path is tried as given, then in ModelsDirectory()). An Error when the model cannot be read:
// there is no built-in fallback, because a layout for the wrong robot is worse than none.
Result<std::vector<std::string>> ServoNamesForSetup(const Setup& setup);

// DescribeGenome / LiftGenome for the robot of setup.robot.model.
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
