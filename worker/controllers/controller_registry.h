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
#include "worker/controllers/genome_layout.h"

namespace simloid {

// Registered controller names, in registration order.
std::vector<std::string> ControllerNames();

// Genome layout of setup.controller for a robot with these servos (order as `evo-worker robot`
// prints them). Controllers without genes (pose, keyframe) return an empty layout. Unknown
// controller types are an Error that lists the known ones.
Result<std::vector<Gene>> DescribeGenome(const Setup& setup,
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

}  // namespace simloid
