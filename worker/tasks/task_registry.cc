#include "worker/tasks/task_registry.h"

#include <cmath>
#include <functional>
#include <numbers>

#include "worker/tasks/locomotion_tasks.h"

namespace simloid {
namespace {

struct PhysicsTask {
  const char* name;
  std::function<std::unique_ptr<Task>(const TaskParams&)> make;
};

const std::vector<PhysicsTask>& PhysicsTasks() {
  static const std::vector<PhysicsTask> tasks = {
      {"stand", [](const TaskParams& p) { return MakeStandTask(p); }},
      {"forward", [](const TaskParams& p) { return MakeLineTask(p, /*right=*/false); }},
      {"sideways", [](const TaskParams& p) { return MakeLineTask(p, /*right=*/true); }},
      {"turn", [](const TaskParams& p) { return MakeTurnTask(p); }},
  };
  return tasks;
}

struct AnalyticTask {
  const char* name;
  std::function<double(std::span<const double>)> fitness;
};

const std::vector<AnalyticTask>& AnalyticTasks() {
  static const std::vector<AnalyticTask> tasks = {
      {"sphere",
       [](std::span<const double> g) {
         double sum = 0;
         for (double x : g) sum += x * x;
         return -sum;
       }},
      {"rastrigin",
       [](std::span<const double> g) {
         double sum = 10.0 * static_cast<double>(g.size());
         for (double x : g) sum += x * x - 10.0 * std::cos(2 * std::numbers::pi * x);
         return -sum;
       }},
      // The two functions the CMA-ES authors' reference figures are quoted for (tests/master/
      // cma_es_test.cc holds them): ill-conditioned (axis scales 1 to 1e3) and curved-valley.
      {"ellipsoid",
       [](std::span<const double> g) {
         const double last = static_cast<double>(g.size()) - 1;
         double sum = 0;
         for (size_t i = 0; i < g.size(); ++i) {
           const double exponent = last > 0 ? 6.0 * static_cast<double>(i) / last : 0.0;
           sum += std::pow(10.0, exponent) * g[i] * g[i];
         }
         return -sum;
       }},
      {"rosenbrock",
       [](std::span<const double> g) {
         double sum = 0;
         for (size_t i = 0; i + 1 < g.size(); ++i) {
           const double valley = g[i] * g[i] - g[i + 1], offset = g[i] - 1;
           sum += 100 * valley * valley + offset * offset;
         }
         return -sum;
       }},
  };
  return tasks;
}

}  // namespace

std::vector<std::string> TaskNames() {
  std::vector<std::string> names;
  for (const auto& t : PhysicsTasks()) names.push_back(t.name);
  for (const auto& t : AnalyticTasks()) names.push_back(t.name);
  return names;
}

Result<std::unique_ptr<Task>> CreateTask(const Setup& setup) {
  const std::string& type = setup.task().type();
  for (const auto& t : PhysicsTasks())
    if (type == t.name) return t.make(setup.task());
  if (IsAnalyticTask(type))
    return MakeError("task.type: '" + type +
                     "' is an analytic test function without a physics episode");
  std::string known;
  for (const std::string& n : TaskNames()) known += (known.empty() ? "" : ", ") + n;
  return MakeError("task.type: unknown task '" + type + "', expected one of: " + known);
}

bool IsAnalyticTask(const std::string& type) {
  for (const auto& t : AnalyticTasks())
    if (type == t.name) return true;
  return false;
}

std::optional<double> EvaluateAnalyticTask(const Setup& setup, std::span<const double> genome) {
  for (const auto& t : AnalyticTasks())
    if (setup.task().type() == t.name) return t.fitness(genome);
  return std::nullopt;
}

}  // namespace simloid
