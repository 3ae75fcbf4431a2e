#pragma once
// The status document shared by `evo-ctl status` (from the file or from the master's socket)
// and the master itself, so both sources print the same keys.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/json_io.h"
#include "common/status.h"
#include "master/store/store.h"

namespace simloid::master {

struct RunStatus {
  int64_t id = 0;
  std::string name, state, stop_reason;
  std::string error;  // why the run paused itself: "WORKER: message"
  uint64_t generation = 0, max_generations = 0, population = 0;
  std::optional<double> best_fitness, mean_fitness;  // of the last completed generation
  std::optional<double> best_so_far;                 // of every completed generation
  uint64_t evaluations = 0, duplicates = 0;
  // CMA-ES's evaluation budget (cma_es.max_evaluations); 0 when the run has none.
  uint64_t max_evaluations = 0;
  // evaluation.episodes: each evaluation is that many episodes (K worlds, robust fitness).
  uint32_t episodes_per_evaluation = 1;
  double evals_per_second = 0;
  std::optional<double> seconds_to_limit;  // at the current rate; none when ended or unknown
  std::string algorithm = "GA";
  std::optional<double> sigma;  // CMA-ES step size (normalized units); none for the GA
  uint32_t restarts = 0;
  // New worlds each generation (evolution.randomize_episodes with randomized worlds or a rough
  // floor from the episode seed): best_so_far is then the maximum over draws of different
  // worlds, the luckiest, not what the genome walks. False when the stored setup does not parse.
  bool noisy_fitness = false;
};

struct WorkerStatus {
  std::string name, host, build_id;
  uint32_t in_flight = 0;
  uint64_t evaluations = 0;
  double evals_per_second = 0;
  double last_contact_seconds = 0;
};

// The limit that ends a run is the one shown beside its progress: "G/M" generations, or "G"
// where an evaluation budget ends it first ("E/B" evaluations), since a CMA-ES budget ends
// a run long before a generation limit such as the shipped setups' 100,000, which would read
// as barely begun. One rule for the text table and the web pages.
struct Progress {
  std::string generation, evaluations;
  bool budget_ends_first = false;
};
Progress FormatProgress(uint64_t generation, uint64_t max_generations, uint64_t evaluations,
                        uint64_t max_evaluations, uint64_t population);

// From a runs row (its setup text gives the limits); cheap: no scan of generations.
RunStatus RunStatusFromRecord(const store::RunRecord& record);

// {"source": ..., "runs": [...], "workers": [...]}. Per run: name, state, generation,
// best_fitness, mean_fitness, evaluations, evals_per_second (+ id, max_generations, ...).
Json StatusDocument(const std::vector<RunStatus>& runs, const std::vector<WorkerStatus>& workers,
                    const std::string& source);

// Status read from the database alone (read-only connection): workers are those attached at
// their last refresh and heard from within kAttachedWindowSeconds.
inline constexpr double kAttachedWindowSeconds = 15;
Result<Json> StatusFromStore(store::Store& store);

// What `evo-ctl best` asks for: by default the best individual of the run's completed
// generations; with `generation`, the best of that completed generation; with `mean`, the mean
// of the CMA-ES distribution that generation (default: the newest) was sampled around.
struct BestQuery {
  bool mean = false;
  std::optional<uint64_t> generation;
};

// `evo-ctl best RUN`: {"run", "run_id", "fitness", "genome" (array), "generation", "index",
// "episode_seed" (decimal string), "noisy_fitness" (the run draws new worlds each generation,
// so its best is the luckiest draw)}; with query.mean {"run", "run_id", "kind": "cma_mean",
// "genome", "generation", "sigma"} and no fitness (the mean itself is never played by the run).
// An Error when the run is unknown, has no completed generation yet, or (mean) is not CMA-ES.
// Genes survive the JSON round trip bit for bit (shortest round-trip form).
Result<Json> BestDocument(store::Store& store, const std::string& run_key,
                          const BestQuery& query = {});

// `evo-ctl history RUN`: {"run", "run_id", "generations": [{generation, best, mean, min}]} over
// the completed generations, oldest first.
Result<Json> HistoryDocument(store::Store& store, const std::string& run_key);

// The human-readable table of a status document.
std::string FormatStatus(const Json& status);

// `evo-ctl history --summary`: the best fitness per generation as a sparkline of unicode
// blocks, then a table of about eight rows (generation, evaluations so far, best, mean,
// sigma) with 3-4 significant digits, for a person rather than a program.
std::string FormatHistorySummary(const Json& history);

}  // namespace simloid::master
