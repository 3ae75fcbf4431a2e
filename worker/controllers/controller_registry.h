#pragma once
// Name -> factory for controllers ("pose", "keyframe", "sine", "neural_oscillator"). A factory
// validates its part of the setup and the genome size and returns an Error instead of a
// half-built controller. Adding a controller = one class + one registration (the table in
// controller_registry.cc) + its layout (common/genome/genome_layout.cc).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/genome/genome_layout.h"
#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/controllers/controller.h"

namespace simloid {

// Registered controller names, in registration order (ControllerTypesWithLayouts()'s).
std::vector<std::string> ControllerNames();

// REQUIRES: genome.size() == DescribeGenome(...).size() (else an Error naming both sizes).
Result<std::unique_ptr<Controller>> CreateController(const Setup& setup,
                                                     std::span<const std::string> servo_names,
                                                     std::span<const double> genome);

}  // namespace simloid
