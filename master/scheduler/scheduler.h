#pragma once
// The master's dispatch rules, apart from sockets, the store and the clock: which session gets
// which individual, how long its lease lasts, what happens when a lease ends without a result
// (re-queue, attempt counted, failed after kMaxAttempts), backup copies of old leases, credit
// and its caps, and who may complete a key (only a live lease holder). proto/PROTOCOL.md states
// these rules for outside implementers; this is where they live, so they are tested alone
// (tests/master/scheduler_test.cc) without sockets or sleeps.
//
// The broker (master/broker/master.cc) feeds it events (a Hello, a Result, a Goodbye, the time)
// and does what it answers: it sends the Work of each Assignment, and writes each ItemChange to
// the store. Time only comes in as arguments: nothing here reads a clock.
//
// Invariant: an item that still wants a result (open) of a run that is not ended is queued or
// leased, never neither, so no item is forgotten.
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace simloid::master {

// A lease lasts the item's wall-clock limit plus this: enough for start-up and transfer.
inline constexpr std::chrono::seconds kLeaseGrace{30};
// After this many leases of proven sessions ended without a result an individual is marked
// failed (ranked last): a genome that crashes every worker must not stall its run forever.
inline constexpr uint32_t kMaxAttempts = 5;
// Backup copies: at most this many live leases per individual, and only of leases older than
// max(kBackupMinAge, 2 x the run's mean episode time), so near-finished work is not duplicated.
inline constexpr uint32_t kMaxCopies = 3;
inline constexpr std::chrono::milliseconds kBackupMinAge{1000};
// Credit: a proven session (its name has delivered a counted result) may hold at most
// max(1, ceil(P / 2)) items, P the largest population served, and never more than
// kMaxSessionItems; a new session holds one item until its first result counts. Credit past the
// cap is discarded, so no announcement can take a generation hostage.
inline constexpr uint32_t kMaxSessionItems = 64;

// One individual of one generation of one run.
struct WorkKey {
  int64_t run = 0;
  uint64_t generation = 0;
  uint32_t index = 0;
  friend bool operator==(const WorkKey&, const WorkKey&) = default;
};

// A Work to send: `session` now holds a lease on `key`.
struct Assignment {
  std::string session;
  WorkKey key;
  uint32_t attempt = 0;  // Work.attempt: dispatches of the individual, this one included
  std::chrono::milliseconds lease{0};  // Work.lease_ms
  bool backup = false;                 // a copy of an item another session still holds
};

// An item of the current generation whose last lease ended without a result: back in the queue
// (the store keeps `attempts`), or failed.
struct ItemChange {
  WorkKey key;
  bool failed = false;
  uint32_t attempts = 0;
};

struct ExpiredLease {
  std::string session;
  WorkKey key;
};

enum class RunMode {
  kRunning,  // its items are dispatched
  kPaused,   // queued items wait; leases run on
  kEnded,    // stopped or finished: nothing is queued or re-queued again
};

class Scheduler {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  // How long one item may take: one genome's `episodes` episodes of at most
  // `wall_limit_seconds` each (setup.task.wall_limit_seconds, setup.evaluation.episodes).
  struct Limits {
    double wall_limit_seconds = 0;
    uint32_t episodes = 1;
  };
  struct ItemStart {
    bool open = true;       // wants a result (the others are done, failed or inherited)
    uint32_t attempts = 0;  // counted so far (from the store after a restart)
  };

  // The lease of an item with these limits for a session already holding `held` leases: items
  // queued at the worker wait for the ones before them.
  static std::chrono::milliseconds LeaseLength(const Limits& limits, size_t held);

  // --- Runs. ---
  void AddRun(int64_t run, RunMode mode, const Limits& limits);
  void SetLimits(int64_t run, const Limits& limits);
  void SetMode(int64_t run, RunMode mode);
  // The run's generation is now `generation`: its open items are queued in index order. Leases
  // of earlier generations run on until they end, but complete nothing and re-queue nothing.
  void StartGeneration(int64_t run, uint64_t generation, const std::vector<ItemStart>& items);
  // Forgets the run and every lease on it (their results are stale).
  void RemoveRun(int64_t run);

  // --- Sessions (one per Hello). ---
  // A session starts with credit `announced` within its cap (at most kMaxSessionItems kept for
  // when it is proven). Opening an open session first closes it.
  std::vector<ItemChange> Open(const std::string& session, bool proven, uint32_t announced);
  // The session ends (Goodbye, silence, a new Hello): its leases end at once, and items no one
  // else holds go back to the queue.
  std::vector<ItemChange> Close(const std::string& session);
  // Credit{n} or Result.credit: credit grows, up to the session's cap minus what it holds.
  void AddCredit(const std::string& session, uint64_t n);
  // The session's name delivered a counted result: its cap grows, and the credit it announced
  // at Hello is granted (within the new cap).
  void Prove(const std::string& session);

  // --- Dispatch. ---
  // Queued items for every session with credit, one at a time per session in turn, runs in
  // turn (fair share).
  std::vector<Assignment> Dispatch(TimePoint now);
  // The same, then backup copies for sessions with credit left: when no running run has a
  // queued item, a copy of the oldest lease held by another session that is older than
  // max(kBackupMinAge, 2 x its run's mean episode time), at most kMaxCopies live leases per item.
  std::vector<Assignment> DispatchWithBackups(TimePoint now);

  // --- Results and time. ---
  // Whether `session` holds a live lease on `key`: the only sessions whose results may count.
  bool Holds(const std::string& session, const WorkKey& key) const;
  // A counted result for `key` (of the current generation): nothing more is dispatched for it.
  // `wall_seconds` (capped by the wall limit) feeds the mean episode time of backup timing.
  void Complete(const WorkKey& key, double wall_seconds);
  // The session's lease on `key` ends because its result came (counted or not). Then `credit`
  // comes back (Result.credit), within the cap.
  std::optional<ItemChange> EndLease(const std::string& session, const WorkKey& key,
                                     uint64_t credit);
  // Leases past their deadline end: each gives its session one credit back (within the cap),
  // their items go back to the queue or fail. `expired` receives the leases that ended.
  std::vector<ItemChange> Expire(TimePoint now, std::vector<ExpiredLease>* expired);

  // --- Reading. ---
  bool HasSession(const std::string& session) const { return sessions_.count(session) > 0; }
  bool proven(const std::string& session) const;
  uint32_t credit(const std::string& session) const;
  size_t held(const std::string& session) const;  // live leases
  // Items the session may hold at once (credit + live leases).
  uint32_t Cap(const std::string& session) const;
  uint32_t attempts(const WorkKey& key) const;    // 0 for an unknown key
  uint32_t dispatches(const WorkKey& key) const;  // Work.attempt of the last dispatch
  uint32_t live_leases(const WorkKey& key) const;
  bool open(const WorkKey& key) const;  // still wants a result
  bool queued(const WorkKey& key) const;
  size_t leases_in_flight() const { return leases_.size(); }
  size_t queue_depth() const;  // queued items of running runs
  double mean_episode_seconds(int64_t run) const;

 private:
  struct Item {
    bool open = true;
    bool queued = false;
    uint32_t attempts = 0;    // leases of proven sessions that ended without a result
    uint32_t dispatches = 0;  // every Work sent for it
    uint32_t live_leases = 0;
  };
  struct Run {
    RunMode mode = RunMode::kRunning;
    Limits limits;
    uint64_t generation = 0;
    std::vector<Item> items;
    std::deque<uint32_t> queue;
    double mean_episode_seconds = 0;  // EWMA of counted results' wall time
  };
  struct Lease {
    WorkKey key;
    std::string session;
    TimePoint dispatched, deadline;
  };
  struct Session {
    bool proven = false;
    uint32_t credit = 0;
    uint32_t announced = 0;        // Hello.credit (at most kMaxSessionItems), granted once proven
    std::vector<uint64_t> leases;  // ids, oldest first
  };

  uint32_t CapOf(const Session& s) const;
  void AddCreditTo(Session& s, uint64_t n) const;
  Item* Find(const WorkKey& key);
  const Item* Find(const WorkKey& key) const;
  bool HoldsIn(const Session& s, const WorkKey& key) const;
  // Dispatches one item to the session: a queued one, else (with `backups`) a backup copy.
  bool DispatchOne(const std::string& id, Session& s, bool backups, TimePoint now,
                   std::vector<Assignment>* out);
  void Grant(const std::string& id, Session& s, Run& run, const WorkKey& key, bool backup,
             TimePoint now, std::vector<Assignment>* out);
  std::optional<ItemChange> Release(uint64_t lease_id);
  std::optional<ItemChange> Requeue(int64_t run_id, Run& run, uint32_t index);

  std::map<int64_t, Run> runs_;
  // Sessions by routing id, ordered so that dispatch turns do not depend on hashing.
  std::map<std::string, Session> sessions_;
  std::map<uint64_t, Lease> leases_;  // by id = dispatch order, oldest first
  uint64_t next_lease_ = 1;
  size_t rr_run_ = 0;  // fair share: the next run to serve first
};

}  // namespace simloid::master
