#pragma once
// `evo-worker --master tcp://HOST:PORT [--jobs N] [--name NAME]`: N episode processes pulling
// work from one master. Processes, not threads, because ODE keeps global state (QuickStep's
// random generator is reseeded per episode), so two episodes in one process would disturb each
// other's bits. The parent only supervises: it forwards SIGINT/SIGTERM and restarts a child
// that died (a crash in one episode must not take the worker off the cluster).
#include <chrono>
#include <cstdint>
#include <string>

#include "worker/net/session.h"

namespace simloid::cli {

struct WorkerModeOptions {
  std::string endpoint;
  uint32_t jobs = 0;      // 0 = the machine's cores
  std::string name;       // default host:pid; children are NAME/1..NAME/N
  uint32_t prefetch = 0;  // items queued per process beyond the running one
  // CURVE keys, Z85 (see SessionOptions); empty: plain connection.
  std::string server_public_key, public_key, secret_key;
  // Testing only: sleep this long before each episode, to have episodes to interrupt.
  std::chrono::milliseconds test_delay{0};
};

// Runs until SIGINT/SIGTERM; returns the process exit code (0 after a clean detach).
int RunWorkerMode(const WorkerModeOptions& options);

// One episode for one job (RunEpisode); failures become JobResult::error.
net::JobResult Evaluate(const net::Job& job, std::chrono::milliseconds test_delay = {});

}  // namespace simloid::cli
