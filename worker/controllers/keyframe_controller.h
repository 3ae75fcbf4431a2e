#pragma once
// Plays a keyframe-transition motion (§4.1, file format in docs/keyframes.md) from
// setup.controller.keyframe.file. No genes.
#include <memory>
#include <span>
#include <string>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/controllers/controller.h"
#include "worker/controllers/keyframes.h"

namespace simloid {

Result<std::unique_ptr<Controller>> CreateKeyframeController(
    const KeyframeParams& params, std::span<const std::string> servo_names);

// The same for a motion already in memory (the exporter's round trip, tests).
Result<std::unique_ptr<Controller>> CreateKeyframeController(
    const KeyframeMotion& motion, std::span<const std::string> servo_names);

}  // namespace simloid
