#include "worker/cli/replay_output.h"

#include <cstdio>

#include "worker/tasks/task_registry.h"

namespace simloid {

bool OpenReplayOutput(const Setup& setup, const std::string& path, std::ofstream& out) {
  if (IsAnalyticTask(setup.task().type())) {
    std::fprintf(stderr, "error: --replay: task.type %s has no physics to replay\n",
                 setup.task().type().c_str());
    return false;
  }
  out.open(path, std::ios::trunc);
  if (!out) {
    std::fprintf(stderr, "error: %s: cannot open replay file for writing\n", path.c_str());
    return false;
  }
  return true;
}

}  // namespace simloid
