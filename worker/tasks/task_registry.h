#pragma once
// Name -> factory for tasks ("stand", "forward", "sideways", "turn"), plus the physics-free
// test functions ("sphere", "rastrigin") that score a genome directly. Adding a task = one class
// + one registration (the table in task_registry.cc).
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/tasks/task.h"

namespace simloid {

// Every registered task name: the physics tasks, then the analytic ones.
std::vector<std::string> TaskNames();

// A physics task. Unknown names are an Error listing the known ones; analytic tasks are an
// Error too (they have no episode: use EvaluateAnalyticTask).
Result<std::unique_ptr<Task>> CreateTask(const Setup& setup);

// True for tasks that need no physics episode.
bool IsAnalyticTask(const std::string& type);

// Fitness (higher is better) of an analytic task; nullopt if setup.task.type is not one.
//   sphere:    -sum g^2                               (maximum 0 at g = 0)
//   rastrigin: -(10 n + sum (g^2 - 10 cos(2 pi g)))   (maximum 0 at g = 0, many local optima)
std::optional<double> EvaluateAnalyticTask(const Setup& setup, std::span<const double> genome);

}  // namespace simloid
