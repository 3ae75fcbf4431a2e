#pragma once
// The master: one thread that owns the ROUTER socket, the runs' in-memory state and the Store.
// It hands out individuals to workers that ask (credit) as its Scheduler says
// (master/scheduler/scheduler.h: leases, expiry, backups, re-queue, credit), expires silent
// workers, keeps the first result per individual, group-commits results and generation
// transitions, and breeds the next generation through the ask–tell seam
// (master/evolution/optimizer.h: the thesis's GA or CMA-ES); the broker knows no algorithm.
// Protocol: proto/PROTOCOL.md. Database: master/store/SCHEMA.md.
//
// Invariants:
//  - Durable state is always a consistent prefix: a generation transition (its last result,
//    its summary, the next generation's individuals) is one transaction; results are
//    acknowledged to workers only after their transaction committed.
//  - In-memory state may run ahead of the file (the next generation is dispatched before its
//    transaction commits); after a crash it is rebuilt bit for bit from the file, because a
//    generation is a pure function of the optimizer state stored with the previous one, the
//    seed and the previous fitness values.
//  - Network input never ends the loop: bad messages are logged with their peer and dropped.
//    A failing disk does (Run() returns the error; the file holds the last commit).
//
// Thread rules: everything on the thread that calls Run(), except RequestStop().
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <zmq.hpp>

#include "common/auth/keys.h"
#include "common/auth/zap.h"
#include "common/status.h"
#include "master/evolution/ga.h"
#include "master/evolution/optimizer.h"
#include "master/metrics/metrics.h"
#include "master/scheduler/scheduler.h"
#include "master/store/store.h"
#include "proto/protocol.pb.h"
#include "proto/setup.pb.h"

namespace simloid::master {

// Results are committed together every kCommitInterval or kCommitMaxResults, whichever comes
// first: one fsync per batch instead of per result (group commit), at most 5 ms of latency
// before a result is acknowledged.
inline constexpr std::chrono::milliseconds kCommitInterval{5};
inline constexpr size_t kCommitMaxResults = 2000;
// Leases, credit, backups and attempts: master/scheduler/scheduler.h (kLeaseGrace, kMaxAttempts,
// kMaxCopies, kBackupMinAge, kMaxSessionItems).
// Numbers a result may carry: finite, and within these bounds (a fitness this large is a bug
// or a lie; it would also poison the generation's mean).
inline constexpr double kMaxAbsFitness = 1e12;
inline constexpr double kMaxEpisodeSeconds = 1e6;
// Bad-input log lines: at most this many per second over all peers and per kind of complaint
// (the rest are counted and summarized), and per-peer counters for at most this many peers.
inline constexpr int kBadInputLinesPerSecond = 30;
inline constexpr int kBadInputLinesPerKind = 5;
inline constexpr size_t kMaxTrackedBadPeers = 4096;
// Names whose sessions have delivered a counted result (bounded: only real work gets in).
inline constexpr size_t kMaxProvenNames = 65536;
// Worker rows in the database are refreshed this often (status from --db shows last contact).
inline constexpr std::chrono::seconds kWorkerTouchInterval{5};
// Housekeeping (expiry, heartbeats, backups) runs at this granularity.
inline constexpr std::chrono::milliseconds kTick{100};

struct MasterOptions {
  std::string db_path;
  std::string bind = "tcp://127.0.0.1:5555";
  bool exit_when_done = false;
  // CURVE: the key directory of `evo-ctl keygen` (common/auth/keys.h). Empty: no
  // authentication, allowed only on loopback unless `insecure`.
  std::string keys_dir;
  bool insecure = false;
  // Counters and gauges for `--metrics` (master/metrics/metrics.h); null: none kept.
  std::shared_ptr<metrics::Metrics> metrics;
  // Called every kTick from the loop (evo-master supervises its local workers here).
  std::function<void()> on_tick;
};

class Master {
 public:
  // Opens (or creates) the database, reloads every unfinished run, binds the socket.
  static Result<std::unique_ptr<Master>> Create(const MasterOptions& options);
  ~Master();

  // Adds a run (generation 0 is created in the same transaction). Returns its number.
  Result<int64_t> AddRun(const Setup& setup);
  // What `evo-master --setup S` does, so that running the same command again after a crash
  // resumes instead of starting a second copy that competes for the workers: an unfinished run
  // of S's name whose stored setup, as this build reads it, is S is resumed as it stands; one
  // whose setup differs is an error that names it and the ways on; a finished run of S's name
  // and setup is left as it is (running it again would repeat its bits); otherwise S is added.
  struct AddedRun {
    int64_t id = 0;
    bool resumed = false;   // the run was already in the database
    bool finished = false;  // ... and had finished: nothing was added
  };
  Result<AddedRun> AddOrResumeRun(const Setup& setup);

  // The endpoint a local client connects to (port 0 in --bind is resolved).
  const std::string& endpoint() const { return endpoint_; }

  // Serves until RequestStop() or, with exit_when_done, until every run has ended. Commits
  // everything before returning. An Error means the database could not be written.
  Status Run();
  // Async-signal-safe.
  void RequestStop() { stop_requested_.store(true); }

  // True when no run is running or paused (all finished or stopped, or none at all).
  bool AllDone() const;
  // One line per run that this master served: best fitness, generation, index, genome.
  std::string Summary();
  // The document of `evo-ctl status --json`.
  nlohmann::ordered_json StatusJson();

 private:
  // The newest finished run named `name` whose stored setup, as this build reads it, is `given`.
  Result<std::optional<int64_t>> FinishedRunWithSetup(const std::string& name, const Setup& given);
  using Clock = std::chrono::steady_clock;

  struct Individual {
    std::vector<double> genome;
    using State = store::ItemStatus;  // as stored: pending until a result counts
    State state = State::kPending;
    double fitness = 0;
    std::string worker, build_id;  // of the result that counted
  };

  struct LiveRun {
    store::RunRecord record;
    Setup setup;
    std::vector<Gene> layout;
    // Asked for the current generation; optimizer_state is what it was asked from (stored
    // with the generation, see optimizer.h).
    std::unique_ptr<evo::Optimizer> optimizer;
    std::string optimizer_state;
    std::optional<double> sigma;
    uint64_t generation = 0;
    uint64_t episode_seed = 0;
    std::vector<Individual> individuals;  // queue and leases: in the scheduler
    uint32_t remaining = 0;               // individuals without a result
    uint64_t generation_evaluations = 0;
    double generation_started_at = 0;  // Unix seconds (database)
    Clock::time_point generation_started;
    bool dirty = false;            // runs row changed since the last commit
    uint32_t errors_in_a_row = 0;  // error results since the last good one (or resume)
    std::string first_error;       // of that streak: "WORKER: message"
    bool active() const { return record.state == store::RunState::kRunning; }
    bool live() const { return record.live(); }
  };

  struct Peer {
    std::string id;  // routing id
    std::string name, host, build_id;
    uint32_t pid = 0, cores = 0;
    Clock::time_point last_heard, last_sent;  // credit, leases, proven: in the scheduler
    uint64_t evaluations = 0;
    uint64_t window_evaluations = 0;
    double rate = 0;  // EWMA evaluations per second
    double first_seen = 0;
    std::vector<wire::ItemKey> acks;  // sent after the next commit
  };

  Master(MasterOptions options, std::unique_ptr<store::Store> store);
  Status Bind();
  Status LoadRuns();
  Status LoadRun(const store::RunRecord& stored);
  Result<std::vector<double>> StartingGenome(const Setup& setup);

  // The open batch: every write goes into it; Commit() makes it durable and sends the acks.
  // Write is the sink of every store write: the first failure becomes fatal_, which rolls the
  // batch back and ends Run() with that error, so a write's caller need not check it.
  void Write(const Status& s);
  Status EnsureBatch();
  Status CommitBatch();

  void Receive();
  // With --keys: whether the peer's key (still) allows this message; answers a refused control
  // request itself.
  bool Authorized(const std::string& peer, zmq::message_t& frame, const wire::Envelope& e);
  void Handle(const std::string& peer, const wire::Envelope& e);
  void HandleHello(const std::string& peer, const wire::Hello& hello);
  void HandleResult(const std::string& peer, const wire::Result& result);
  void HandleGoodbye(const std::string& peer, const wire::Goodbye& goodbye);
  void HandleControl(const std::string& peer, const wire::ControlRequest& request);
  void Send(const std::string& peer, const wire::Envelope& e);

  // Sends what the scheduler assigns: queued items, and with `backups` backup copies too.
  void Dispatch(bool backups = false);
  void SendWork(const Assignment& a);
  // Items whose last lease ended without a result: their attempts stored, or marked failed.
  void Reissued(const std::vector<ItemChange>& changes);
  static Scheduler::Limits LimitsOf(const Setup& setup);
  static RunMode ModeOf(store::RunState state);
  void DropPeer(const std::string& peer, const std::string& why);
  void Housekeeping();
  void Rejected(const char* reason);  // a result dropped, for the metrics
  // One log line per bad message, within kBadInputLinesPerSecond over all peers.
  void BadInput(const std::string& peer, const std::string& why);
  // Whether one more line about bad input or an unproven session fits this second's budget.
  bool LogAllowed(const std::string& kind);
  void PublishGauges();
  static metrics::RunGauges RunGaugesOf(const LiveRun& run);

  Status CompleteGeneration(LiveRun& run);
  Status StartGeneration(LiveRun& run, uint64_t generation, std::vector<evo::Individual> next);
  Status SetRunState(LiveRun& run, store::RunState state, const std::string& reason);
  // `evo-ctl set`: evolution parameters of an unfinished run, from its next generation on.
  // The returned line says from which generation on what now holds (evo-ctl prints it).
  Result<std::string> ChangeParameters(LiveRun& run, const std::vector<std::string>& assignments);
  LiveRun* FindRun(const std::string& name_or_number);
  Status TouchWorker(const Peer& peer, bool attached);

  MasterOptions options_;
  std::unique_ptr<store::Store> store_;
  zmq::context_t ctx_{1};
  std::shared_ptr<auth::KeyRing> keyring_;  // with --keys
  std::unique_ptr<auth::ZapHandler> zap_;   // before socket_: it must outlive no socket
  zmq::socket_t socket_;
  std::string endpoint_;
  std::atomic<bool> stop_requested_{false};
  std::optional<Error> fatal_;

  std::map<int64_t, LiveRun> runs_;  // live runs (running or paused), by number
  std::vector<int64_t> served_;      // runs this master worked on, for Summary()
  std::map<std::string, std::string> setups_by_hash_;
  std::unordered_map<std::string, Peer> peers_;
  Scheduler scheduler_;  // sessions by the same routing ids as peers_

  size_t batch_results_ = 0;
  Clock::time_point batch_opened_;
  Clock::time_point last_tick_, last_touch_, last_rate_;
  std::unordered_map<std::string, uint64_t> bad_messages_;  // per peer, to rate-limit logs
  Clock::time_point bad_window_;
  int bad_lines_in_window_ = 0;
  std::map<std::string, int> bad_kinds_in_window_;  // bounded: kinds are our own message texts
  uint64_t bad_suppressed_ = 0;
  std::set<std::string> proven_names_;
  uint64_t total_evaluations_ = 0;
  uint64_t refused_reported_ = 0;                 // ZAP refusals already added to the metrics
  std::vector<metrics::RunGauges> ended_gauges_;  // runs served here that ended, last values
};

}  // namespace simloid::master
