#pragma once
// The master's state in one SQLite file (layout: master/store/SCHEMA.md). This is the only code
// that includes sqlite3.h.
//
// Contract:
//  - Open() refuses, with a message naming the file and the reason, a file that is not a SQLite
//    database, a SQLite database that is not ours, one written by a newer schema, or a damaged
//    one; such a file is left byte for byte as it was. An older schema of ours is migrated
//    forward (kReadWrite only) in one transaction.
//  - Only the master writes: kReadWrite takes an exclusive advisory lock on the file for the
//    Store's lifetime, so a second master is refused instead of interleaving writes.
//    kReadOnly (evo-ctl) never blocks the writer (WAL readers see the last commit).
//  - Writes happen between Begin() and Commit(); nothing is visible or durable before Commit()
//    returns OK. With WAL and synchronous=FULL a committed transaction survives a power cut:
//    the master acknowledges results only after that, and group commit (many results per
//    transaction) keeps the one fsync per commit affordable.
//
// Thread rules: one Store per thread; not thread-safe.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace simloid::store {

// Schema history (SCHEMA.md): 1 = first layout; 2 = status aggregates in runs; 3 = optimizer
// state per generation, algorithm, sigma and restarts; 4 = each episode's fitness
// of a genome's K (individuals.episode_fitness); 5 = the files setups name, by
// content (files), and why a run paused itself (runs.error).
inline constexpr int kSchemaVersion = 5;
// PRAGMA application_id: "SiMo". Marks the file as ours for `file(1)` and for Open().
inline constexpr int32_t kApplicationId = 0x53694d6f;

// States as the code sees them. The database keeps their names (SCHEMA.md: 'running', 'done'...),
// converted in store.cc and nowhere else, so databases written before these enums load as they
// are. StateName gives the stored name, also what status JSON and logs show.
enum class RunState { kRunning, kPaused, kStopped, kFinished };
enum class GenerationState { kEvaluating, kDone };
enum class ItemStatus { kPending, kDone, kFailed };
const char* StateName(RunState state);
const char* StateName(GenerationState state);
const char* StateName(ItemStatus status);

struct RunRecord {
  int64_t id = 0;
  std::string name;
  std::string setup_text;
  std::string setup_hash;
  uint64_t seed = 0;
  RunState state = RunState::kRunning;
  uint64_t generation = 0;   // the generation being evaluated (or the last one)
  uint64_t evaluations = 0;  // episodes whose result counted
  uint64_t duplicates = 0;   // results dropped because one had already counted
  uint64_t stale = 0;        // results for a generation no longer current
  double created_at = 0;     // Unix seconds
  std::optional<double> finished_at;
  std::string stop_reason;
  // Aggregates of the last completed generation, so status never scans (schema 2).
  std::optional<double> best_fitness;
  std::optional<double> mean_fitness;
  // The best of every completed generation: with CMA-ES or re-evaluated survivors a generation's
  // best can fall, and users ask how good the run got. Read from the generations table (one
  // index range per run); never written.
  std::optional<double> best_so_far;
  double evals_per_second = 0;
  // The optimizer (schema 3): "GA" or "CMA_ES", its step size (none for the GA) and restarts.
  std::string algorithm = "GA";
  std::optional<double> sigma;
  uint32_t restarts = 0;

  // Running or paused: a master serves it (finished and stopped runs are over for good).
  bool live() const { return state == RunState::kRunning || state == RunState::kPaused; }
  // Why a run paused itself: the first error of the failing streak, "WORKER: message"
  // (schema 5); empty otherwise.
  std::string error;
};

struct GenerationRecord {
  uint64_t generation = 0;
  GenerationState state = GenerationState::kEvaluating;
  std::optional<double> best, mean, min;
  std::optional<uint32_t> best_index;
  uint64_t evaluations = 0;  // episodes run for this generation (survivors not counted)
  double started_at = 0;
  std::optional<double> finished_at;
  // What this generation was sampled from (optimizer.h SaveState; empty for the GA), and its
  // step size. Written by PutGeneration; read back by OptimizerState, not by Generations.
  std::string optimizer_state;
  std::optional<double> sigma;
};

struct IndividualRecord {
  uint32_t index = 0;
  std::vector<double> genome;
  ItemStatus status = ItemStatus::kPending;
  std::optional<double> fitness;
  std::string origin;  // init | survivor | crossover | copy
  int32_t parent_a = -1, parent_b = -1;
  bool mutated = false;
  uint64_t episode_seed = 0;
  uint32_t attempts = 0;
  std::string worker, build_id, abort_reason;
  uint64_t steps = 0;
  double sim_seconds = 0, wall_seconds = 0;
  std::optional<double> finished_at;
  // setup.evaluation.episodes > 1: each episode's fitness, `fitness` being their aggregate
  // (schema 4); empty for one episode and for survivors.
  std::vector<double> episode_fitness;
};

struct WorkerRecord {
  std::string name, host, build_id;
  uint32_t pid = 0, cores = 0;
  double first_seen = 0, last_seen = 0;
  uint64_t evaluations = 0;
  double evals_per_second = 0;
  bool attached = false;
};

struct BestRecord {
  uint64_t generation = 0;
  uint32_t index = 0;
  double fitness = 0;
  std::vector<double> genome;
  uint64_t episode_seed = 0;  // what `evo-worker eval --episode-seed` needs to replay it
};

class Store {
 public:
  enum class Mode { kReadWrite, kReadOnly };

  static Result<std::unique_ptr<Store>> Open(const std::string& path, Mode mode);
  // Creates a new database at schema `version` (< kSchemaVersion): for migration tests.
  static Status CreateAtVersionForTest(const std::string& path, int version);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::string& path() const { return path_; }
  int schema_version() const { return schema_version_; }

  // --- Writes. REQUIRES: kReadWrite; between Begin() and Commit() (except Begin/Commit). ---
  Status Begin();
  Status Commit();
  void Rollback();
  bool in_transaction() const { return in_transaction_; }

  Result<int64_t> AddRun(const RunRecord& run);
  // Writes every mutable column of runs (state, generation, counters, aggregates...).
  Status UpdateRun(const RunRecord& run);
  // A run's setup after a parameter change (the fields of evo::ChangeableDuringRun()).
  Status UpdateRunSetup(int64_t run, const std::string& setup_text, const std::string& setup_hash);
  Status PutGeneration(int64_t run, const GenerationRecord& generation);  // insert or replace
  Status InsertIndividual(int64_t run, uint64_t generation, const IndividualRecord& ind);
  // Writes the outcome columns (status, fitness, attempts, worker, timings...).
  Status UpdateIndividualResult(int64_t run, uint64_t generation, const IndividualRecord& ind);
  Status UpdateAttempts(int64_t run, uint64_t generation, uint32_t index, uint32_t attempts);
  Status PutWorker(const WorkerRecord& worker);
  Status AddEvent(std::optional<int64_t> run, const std::string& kind, const std::string& detail);
  Status SetMeta(const std::string& key, const std::string& value);
  // A file a setup names by content (common/setup_files.h); stored once per hash.
  Status PutFile(const std::string& sha256_hex, const std::string& content);

  // --- Reads (both modes). ---
  Result<std::optional<std::string>> GetMeta(const std::string& key);
  Result<std::vector<RunRecord>> Runs();
  // A run by number (id) or name; of several runs with one name, the newest.
  Result<RunRecord> FindRun(const std::string& name_or_number);
  Result<std::vector<IndividualRecord>> Individuals(int64_t run, uint64_t generation);
  Result<std::vector<GenerationRecord>> Generations(int64_t run);
  // generations.optimizer_state of one generation; empty when NULL (GA, or schema < 3).
  Result<std::string> OptimizerState(int64_t run, uint64_t generation);
  // The best individual over the run's completed generations (ties: earliest generation, then
  // lowest index); nullopt before the first generation completes.
  Result<std::optional<BestRecord>> Best(int64_t run);
  Result<std::vector<WorkerRecord>> Workers();
  Result<std::string> File(const std::string& sha256_hex);
  struct Event {
    int64_t id = 0;
    double time = 0;
    std::optional<int64_t> run;
    std::string kind, detail;
  };
  Result<std::vector<Event>> Events(std::optional<int64_t> run);

 private:
  class Stmt;
  Store(std::string path, sqlite3* db, int lock_fd, Mode mode);
  Status Exec(const char* sql);
  Result<sqlite3_stmt*> Prepare(const char* sql);
  Error SqlError(const std::string& what) const;
  Status Migrate();

  std::string path_;
  sqlite3* db_ = nullptr;
  int lock_fd_ = -1;
  Mode mode_;
  int schema_version_ = 0;
  bool in_transaction_ = false;
  std::vector<std::pair<const char*, sqlite3_stmt*>> statements_;
};

// Genomes are stored as little-endian IEEE-754 float64 arrays (numpy: dtype '<f8').
std::string EncodeGenome(const std::vector<double>& genome);
std::vector<double> DecodeGenome(const void* data, size_t bytes);

// Wall-clock Unix seconds as stored in the database.
double UnixNow();

// A run key that is a run number: all digits and within int64. Anything else (a name, or a
// number too large to be one) is nullopt and is looked up as a name, so no key can throw.
std::optional<int64_t> ParseRunNumber(const std::string& key);

}  // namespace simloid::store
