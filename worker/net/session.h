#pragma once
// The worker's side of the protocol behind one small object, so that a worker's main loop is
//
//   std::optional<JobResult> result;
//   while (auto job = session.Next(result)) result = Evaluate(*job);
//
// Session owns a socket thread (Session::Link in session.cc, one method per message of
// proto/PROTOCOL.md): hello, credit, heartbeats, setup fetch by hash, resending unacknowledged
// results, reconnect with back-off. Episodes run on the caller's thread, so a
// long episode never silences the heartbeat, and ODE (global state) stays on one thread.
//
// Thread rules: Next() from one thread only; RequestStop() from anywhere, including a signal
// handler (it only stores an atomic and writes an eventfd).
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "proto/protocol.pb.h"
#include "proto/setup.pb.h"

namespace simloid::net {

struct Job {
  wire::ItemKey key;
  uint32_t attempt = 0;
  std::vector<double> genome;
  std::shared_ptr<const Setup> setup;
  uint64_t episode_seed = 0;
};

struct JobResult {
  wire::ItemKey key;
  uint32_t attempt = 0;
  double fitness = 0;
  bool aborted = false;
  std::string abort_reason;
  uint64_t steps = 0;
  double sim_seconds = 0;
  double wall_seconds = 0;
  std::string error;                    // the episode could not run at all
  std::vector<double> episode_fitness;  // setup.evaluation.episodes > 1: each, in k order
};

struct SessionOptions {
  std::string endpoint;  // tcp://HOST:PORT of the master
  std::string name;
  // Items held at once: 1 = only the running one; more hides the round trip for very short
  // episodes (at the price of items queued behind a slow one).
  uint32_t capacity = 1;
  std::string build_id;  // defaults to simloid::build::kBuildId
  // CURVE (Z85 text, common/auth/keys.h): the master's public key and this worker's pair.
  // All empty: plain connection (a master without --keys, on loopback or --insecure).
  std::string server_public_key, public_key, secret_key;
};

class Session {
 public:
  explicit Session(SessionOptions options);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Hands `result` (if any; it is consumed) to the master and blocks for the next job.
  // Returns nullopt once the session is stopping; the result given with that call is still
  // delivered, then Goodbye.
  std::optional<Job> Next(std::optional<JobResult>& result);

  // Graceful stop: no new work, queued items returned, the running episode finishes.
  // abandon = true: the running episode is returned too and the process exits at once.
  void RequestStop(bool abandon);

  // Statistics for tests and logs.
  uint64_t results_sent() const { return results_sent_.load(); }
  uint64_t reconnects() const { return reconnects_.load(); }

 private:
  struct State;  // shared by the caller's thread and the socket thread
  class Link;    // the socket thread's side of the protocol
  void Loop();

  SessionOptions options_;
  std::unique_ptr<State> state_;
  std::atomic<int> stop_{0};  // 0 running, 1 draining, 2 abandoning
  std::atomic<uint64_t> results_sent_{0}, reconnects_{0};
  int wake_fd_ = -1;  // eventfd: results ready / stop requested
  std::thread io_;
};

}  // namespace simloid::net
