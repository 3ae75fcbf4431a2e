#pragma once
// Gait figures as the `gait` object of `evo-worker eval --json`, `robustness --json` and replay
// headers; the keys are GaitFigures' members (docs/gait-figures.md), SI units.
#include "common/json_io.h"
#include "worker/gait/gait_tracker.h"

namespace simloid::gait {

Json GaitFiguresJson(const GaitFigures& g);

}  // namespace simloid::gait
