#pragma once
// Name -> factory for controllers ("pose", "keyframe", "sine", "neural_oscillator"). A factory
// validates its part of the setup and the genome size and returns an Error instead of a
// half-built controller. Adding a controller = one class + one registration (the table in
// controller_registry.cc).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/controllers/controller.h"

namespace simloid {

// Registered controller names, in registration order.
std::vector<std::string> ControllerNames();

// Genome layout of setup.controller for a robot with these servos (order as `evo-worker robot`
// prints them). Controllers without genes (pose, keyframe) return an empty layout. Unknown
// controller types are an Error that lists the known ones.
Result<std::vector<GeneSpec>> DescribeGenome(const Setup& setup,
                                             std::span<const std::string> servo_names);

// REQUIRES: genome.size() == DescribeGenome(...).size() (else an Error naming both sizes).
Result<std::unique_ptr<Controller>> CreateController(const Setup& setup,
                                                     std::span<const std::string> servo_names,
                                                     std::span<const double> genome);

// Incremental evolution (§4.2.3.2): turns a genome made for `to` but with `from_harmonics`
// sine harmonics into a genome for `to`. Sine: N -> M >= N by inserting zeros for the new terms,
// giving exactly the same targets. Other controllers: the genome itself when its size matches
// `to`'s layout, else an Error naming both sizes.
Result<std::vector<double>> LiftGenome(const Setup& to, uint32_t from_harmonics,
                                       std::span<const double> genome,
                                       std::span<const std::string> servo_names);

// The robot's servo names in servo order, from the URDF named by setup.robot.model (a relative
// path is tried as given, then in ModelsDirectory()). An Error when the model cannot be loaded:
// there is no built-in fallback, because a layout for the wrong robot is worse than none.
Result<std::vector<std::string>> ServoNamesForSetup(const Setup& setup);

// DescribeGenome / LiftGenome for the robot of setup.robot.model (what the master uses).
Result<std::vector<GeneSpec>> GenomeLayoutForSetup(const Setup& setup);
Result<std::vector<double>> LiftGenome(const Setup& to, uint32_t from_harmonics,
                                       std::span<const double> genome);

// The genome a command plays: the genome file at `path`, or the controller's initial values
// when `path` is empty. A file whose size does not fit the layout is an Error naming the file,
// the controller and both sizes, before any controller or world is built.
Result<std::vector<double>> ReadGenomeForLayout(std::span<const GeneSpec> layout,
                                                const std::string& controller_type,
                                                const std::string& path);

}  // namespace simloid
