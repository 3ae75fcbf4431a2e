#pragma once
// Name -> factory for controllers ("pose", "keyframe", "sine", "neural_oscillator"). A factory
// validates its part of the setup and the genome size and returns an Error instead of a
// half-built controller. Adding a controller = one class + one registration.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/controllers/controller.h"

namespace simloid {

// Genome layout of setup.controller for a robot with these servos (order as `evo-worker robot`
// prints them). Controllers without genes (pose, keyframe) return an empty layout.
Result<std::vector<GeneSpec>> DescribeGenome(const Setup& setup,
                                             std::span<const std::string> servo_names);

// REQUIRES: genome.size() == DescribeGenome(...).size() (else an Error naming both sizes).
Result<std::unique_ptr<Controller>> CreateController(const Setup& setup,
                                                     std::span<const std::string> servo_names,
                                                     std::span<const double> genome);

}  // namespace simloid
