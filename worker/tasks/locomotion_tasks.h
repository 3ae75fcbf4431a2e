#pragma once
// The physics tasks (§3.4.4.1, §4.2.3, §4.5). Each scores one episode and names why it aborts:
//   stand:    fitness = seconds upright; "fell" when the hip drops fall_drop_m below its start.
//   forward:  fitness = distance covered by the feet midpoint along the walking direction (the
//             robot's forward axis at the start, flattened onto the floor); "fell" as above,
//             "off_line" when the hip is more than max_deviation_m from the walking line (the line
//             through the hip's start along the walking direction, measured in the x/y plane).
//   sideways: the same along the robot's right axis at the start (§4.5: "rightwards").
//   turn:     fitness = |accumulated turn| about z in degrees, the hip's yaw unwrapped step by
//             step (so 13 turns score 4680, and turning back undoes progress); "fell", or
//             "left_circle" when the hip is more than max_deviation_m (x/y) from its start.
// Aborted episodes score what they achieved until the abort.
#include <memory>

#include "proto/setup.pb.h"
#include "worker/tasks/task.h"

namespace simloid {

std::unique_ptr<Task> MakeStandTask(const TaskParams& params);
// `right` = false: forward; true: sideways (rightwards).
std::unique_ptr<Task> MakeLineTask(const TaskParams& params, bool right);
std::unique_ptr<Task> MakeTurnTask(const TaskParams& params);

}  // namespace simloid
