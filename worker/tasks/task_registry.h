#pragma once
// Name -> factory for tasks ("stand", "forward", "sideways", "turn"), plus the physics-free
// test functions ("sphere", "rastrigin") that score a genome directly.
#include <memory>
#include <optional>
#include <span>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/tasks/task.h"

namespace simloid {

Result<std::unique_ptr<Task>> CreateTask(const Setup& setup);

// True for tasks that need no physics episode.
bool IsAnalyticTask(const std::string& type);

// Fitness (higher is better) of an analytic task; nullopt if setup.task.type is not one.
std::optional<double> EvaluateAnalyticTask(const Setup& setup, std::span<const double> genome);

}  // namespace simloid
