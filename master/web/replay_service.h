#pragma once
// Replays of stored individuals for the viewers. The master side never links physics: a replay
// is made by `evo-worker eval --replay` in a child process, one at a time (so never two for one
// run), from a bounded queue, killed at a wall limit, and kept in a cache folder under a name
// made of (setup hash, genome hash, episode seed), so the same individual is simulated once.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/status.h"

namespace simloid::store {
class Store;
}

namespace simloid::web {

struct ReplayRequest {
  std::string setup_text;
  std::string setup_hash;
  std::vector<double> genome;
  uint64_t episode_seed = 0;
  // The contents of the files the setup names by hash (common/setup_files.h), by hash: the
  // child evo-worker gets them beside the setup, as a worker gets them from the master.
  std::map<std::string, std::string> files;
};

// Those contents for a run's stored setup, from its database.
Result<std::map<std::string, std::string>> SetupFilesFromStore(store::Store& store,
                                                               const std::string& setup_text);

struct ReplayServiceOptions {
  std::string worker_path;  // evo-worker
  std::string cache_dir;    // created when missing
  double wall_limit_seconds = 120;
  size_t max_queue = 16;
};

// evo-worker next to this executable (as evo-master --local-workers finds it).
Result<std::string> WorkerNextToSelf();
// $XDG_CACHE_HOME/simloid/replays, else ~/.cache/simloid/replays, else /tmp/simloid-replays.
std::string DefaultReplayCacheDir();

class ReplayService {
 public:
  explicit ReplayService(ReplayServiceOptions options);
  ~ReplayService();  // kills a running child, drops the queue
  ReplayService(const ReplayService&) = delete;
  ReplayService& operator=(const ReplayService&) = delete;

  struct State {
    enum class Kind { kReady, kQueued, kRunning, kFailed, kBusy } kind = Kind::kQueued;
    std::string path;   // kReady: the replay file
    std::string error;  // kFailed / kBusy: why
    size_t ahead = 0;   // kQueued: jobs before this one
  };
  // Never blocks on a simulation: a cached replay is ready, anything else is queued (or the
  // queue is full: kBusy) and the caller asks again later.
  State Request(const ReplayRequest& request);
  // Blocks until the replay exists or failed (evo-ctl report).
  Result<std::string> Make(const ReplayRequest& request);

  std::string CachePath(const ReplayRequest& request) const;

 private:
  struct Job {
    std::string key, path;
    ReplayRequest request;
  };
  void Loop();
  Status Simulate(const Job& job);

  ReplayServiceOptions options_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;
  std::string running_;
  std::map<std::string, std::string> failed_;
  bool stop_ = false;
  int child_ = -1;
  std::thread thread_;
};

}  // namespace simloid::web
