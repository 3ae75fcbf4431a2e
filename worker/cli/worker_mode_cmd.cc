// Worker mode: `evo-worker --master tcp://HOST:PORT [--jobs N] [--name NAME]` pulls individuals
// from an evo-master until SIGINT/SIGTERM (worker/cli/worker_mode.h).
#include <chrono>
#include <cstdio>

#include "common/auth/keys.h"
#include "worker/cli/commands.h"
#include "worker/cli/worker_mode.h"

namespace simloid::cli {

int RunWorkerFlags(const WorkerFlags& flags) {
  WorkerModeOptions o;
  o.endpoint = flags.endpoint;
  o.jobs = flags.jobs;
  o.name = flags.name;
  o.prefetch = flags.prefetch;
  o.test_delay = std::chrono::milliseconds(flags.test_delay_ms);
  auto keys = auth::LoadClientKeys(flags.keys_dir, flags.server_key, flags.key, "worker");
  if (!keys.ok()) {
    std::fprintf(stderr, "evo-worker: %s\n", keys.error().message.c_str());
    return 2;
  }
  if (*keys) {
    o.server_public_key = (*keys)->server_public_z85;
    o.public_key = (*keys)->own.public_z85;
    o.secret_key = (*keys)->own.secret_z85;
  }
  return RunWorkerMode(o);
}

}  // namespace simloid::cli
