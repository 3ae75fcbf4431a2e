#include "master/broker/status.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/genome/genome_layout.h"
#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "master/evolution/cma_es.h"

namespace simloid::master {
namespace {

Json Optional(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? Json(*v) : Json(nullptr);
}

std::string Num(const Json* v, const char* fmt = "%.6g") {
  if (!v || !v->is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v->get<double>());
  return buf;
}

std::string Str(const Json* v) { return v && v->is_string() ? v->get<std::string>() : "-"; }

std::string Duration(const Json* v) {
  if (!v || !v->is_number()) return "-";
  const double s = v->get<double>();
  char buf[64];
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%.0fm", s / 60);
  else if (s < 172800)
    std::snprintf(buf, sizeof buf, "%.1fh", s / 3600);
  else
    std::snprintf(buf, sizeof buf, "%.1fd", s / 86400);
  return buf;
}

}  // namespace

namespace {

// Whether a genome's fitness depends on the generation that played it: new episode seeds each
// generation, and something that the seed draws (randomized worlds, or a rough floor laid out
// from the episode's seed). Then a run's best compares fitnesses from different worlds and is
// the luckiest of them; with a flat, fixed world the new seeds change nothing.
bool FitnessVariesByGeneration(const Setup& setup) {
  const Floor& floor = setup.simulation().floor();
  return setup.evolution().randomize_episodes() &&
         (setup.randomization().ByteSizeLong() > 0 ||
          (floor.type() == Floor::ROUGH && floor.rough_seed() == 0));
}

// Which limit ends a run, asked once for the text table, the JSON's time to the limit and the web
// page. Before its first generation a CMA-ES run's lambda is unknown (population 0); its budget
// is then taken to come first, as it nearly always does.
bool BudgetEndsFirst(uint64_t max_generations, uint64_t max_evaluations, uint64_t population) {
  return max_evaluations > 0 &&
         (population == 0 || max_generations == 0 ||
          static_cast<double>(max_generations) * static_cast<double>(population) >
              static_cast<double>(max_evaluations));
}

}  // namespace

RunStatus RunStatusFromRecord(const store::RunRecord& r) {
  RunStatus s;
  s.id = r.id;
  s.name = r.name;
  s.state = store::StateName(r.state);
  s.stop_reason = r.stop_reason;
  s.error = r.error;
  s.generation = r.generation;
  s.best_fitness = r.best_fitness;
  s.best_so_far = r.best_so_far;
  s.mean_fitness = r.mean_fitness;
  s.evaluations = r.evaluations;
  s.duplicates = r.duplicates;
  s.evals_per_second = r.evals_per_second;
  s.algorithm = r.algorithm;
  s.sigma = r.sigma;
  s.restarts = r.restarts;
  auto setup = ParseSetupText(r.setup_text, "run " + std::to_string(r.id));
  if (setup.ok()) {
    const Evolution& e = setup->evolution();
    s.noisy_fitness = FitnessVariesByGeneration(*setup);
    s.episodes_per_evaluation = std::max<uint32_t>(1, setup->evaluation().episodes());
    s.max_generations = e.max_generations();
    s.population = e.population();
    // Episodes per generation: the padding, or everyone when survivors are re-evaluated.
    double per_generation =
        e.randomize_episodes() ? e.population() : e.population() - e.selection();
    if (e.algorithm() == Evolution::CMA_ES) {
      // lambda changes with restarts and depends on the genome: the run's own average.
      per_generation = static_cast<double>(r.evaluations) / static_cast<double>(r.generation + 1);
      s.population = static_cast<uint64_t>(std::lround(per_generation));
    }
    // A CMA-ES budget usually ends the run long before its generation limit (100,000 in the
    // shipped setups would read "17 days").
    const uint64_t budget = e.algorithm() == Evolution::CMA_ES ? e.cma_es().max_evaluations() : 0;
    s.max_evaluations = budget;
    if (r.live() && r.evals_per_second > 0) {
      if (BudgetEndsFirst(s.max_generations, budget, s.population)) {
        const double left =
            budget > r.evaluations ? static_cast<double>(budget - r.evaluations) : 0;
        s.seconds_to_limit = left / r.evals_per_second;
      } else if (e.max_generations() > r.generation) {
        s.seconds_to_limit =
            (e.max_generations() - r.generation) * per_generation / r.evals_per_second;
      }
    }
  }
  return s;
}

Progress FormatProgress(uint64_t generation, uint64_t max_generations, uint64_t evaluations,
                        uint64_t max_evaluations, uint64_t population) {
  Progress p{std::to_string(generation), std::to_string(evaluations)};
  const bool budget_ends_first = p.budget_ends_first =
      BudgetEndsFirst(max_generations, max_evaluations, population);
  if (max_evaluations > 0) p.evaluations += "/" + std::to_string(max_evaluations);
  if (!budget_ends_first && max_generations > 0)
    p.generation += "/" + std::to_string(max_generations);
  return p;
}

Json StatusDocument(const std::vector<RunStatus>& runs, const std::vector<WorkerStatus>& workers,
                    const std::string& source) {
  Json run_list = Json::array();
  for (const RunStatus& r : runs) {
    Json v = Json::object();
    v["id"] = r.id;
    v["name"] = r.name;
    v["state"] = r.state;
    v["stop_reason"] = r.stop_reason;
    v["error"] = r.error;
    v["generation"] = r.generation;
    v["max_generations"] = r.max_generations;
    v["population"] = r.population;
    v["best_fitness"] = Optional(r.best_fitness);
    v["best_so_far"] = Optional(r.best_so_far);
    v["mean_fitness"] = Optional(r.mean_fitness);
    v["evaluations"] = r.evaluations;
    v["max_evaluations"] = r.max_evaluations;
    v["episodes_per_evaluation"] = static_cast<uint64_t>(r.episodes_per_evaluation);
    v["duplicates"] = r.duplicates;
    v["evals_per_second"] = r.evals_per_second;
    v["seconds_to_limit"] = Optional(r.seconds_to_limit);
    v["noisy_fitness"] = r.noisy_fitness;
    v["algorithm"] = r.algorithm;
    v["sigma"] = Optional(r.sigma);
    v["restarts"] = static_cast<uint64_t>(r.restarts);
    run_list.push_back(std::move(v));
  }
  Json worker_list = Json::array();
  for (const WorkerStatus& w : workers) {
    Json v = Json::object();
    v["name"] = w.name;
    v["host"] = w.host;
    v["build_id"] = w.build_id;
    v["in_flight"] = static_cast<uint64_t>(w.in_flight);
    v["evaluations"] = w.evaluations;
    v["evals_per_second"] = w.evals_per_second;
    v["last_contact_seconds"] = w.last_contact_seconds;
    worker_list.push_back(std::move(v));
  }
  Json doc = Json::object();
  doc["source"] = source;
  doc["runs"] = std::move(run_list);
  doc["workers"] = std::move(worker_list);
  return doc;
}

Result<Json> StatusFromStore(store::Store& store) {
  auto runs = store.Runs();
  if (!runs.ok()) return runs.error();
  std::vector<RunStatus> statuses;
  for (const store::RunRecord& r : *runs) statuses.push_back(RunStatusFromRecord(r));
  auto workers = store.Workers();
  if (!workers.ok()) return workers.error();
  std::vector<WorkerStatus> attached;
  const double now = store::UnixNow();
  for (const store::WorkerRecord& w : *workers) {
    if (!w.attached || now - w.last_seen > kAttachedWindowSeconds) continue;
    WorkerStatus s;
    s.name = w.name;
    s.host = w.host;
    s.build_id = w.build_id;
    s.evaluations = w.evaluations;
    s.evals_per_second = w.evals_per_second;
    s.last_contact_seconds = now - w.last_seen;
    attached.push_back(std::move(s));
  }
  return StatusDocument(statuses, attached, "db");
}

namespace {

// Generation g of a run's generations, or nullptr.
const store::GenerationRecord* FindGeneration(const std::vector<store::GenerationRecord>& all,
                                              uint64_t g) {
  auto found = std::find_if(all.begin(), all.end(),
                            [&](const store::GenerationRecord& r) { return r.generation == g; });
  return found == all.end() ? nullptr : &*found;
}

// The mean as a genome: the run's stored setup and layout, read as the master reads them, and
// the state that `generation` was asked from.
Result<Json> CmaMeanDocument(store::Store& store, const store::RunRecord& run,
                             std::optional<uint64_t> generation) {
  const std::string what = "run " + std::to_string(run.id) + " '" + run.name + "'";
  auto setup = ParseSetupText(run.setup_text, what);
  if (!setup.ok()) return setup.error();
  if (setup->evolution().algorithm() != Evolution::CMA_ES)
    return MakeError(what +
                     " runs the GA, which keeps no distribution mean: --mean needs a "
                     "CMA-ES run (without --mean: the best individual)");
  // The files a layout may read (the robot model) come from the database, by hash.
  for (const std::string& hash : SetupFileRefs(*setup)) {
    if (HasSetupFile(hash)) continue;
    auto content = store.File(hash);
    if (!content.ok()) return content.error();
    if (Status s = PutSetupFile(hash, *content); !s.ok()) return s.error();
  }
  auto layout = GenomeLayoutForSetup(*setup);
  if (!layout.ok()) return MakeError(what + ": " + layout.error().message);
  auto generations = store.Generations(run.id);
  if (!generations.ok()) return generations.error();
  if (generations->empty()) return MakeError(what + " has no generation yet");
  const uint64_t g = generation.value_or(generations->back().generation);
  if (FindGeneration(*generations, g) == nullptr)
    return MakeError(what + " has no generation " + std::to_string(g) + " (generations 0.." +
                     std::to_string(generations->back().generation) + ")");
  auto state = store.OptimizerState(run.id, g);
  if (!state.ok()) return state.error();
  if (state->empty())
    return MakeError(what + " generation " + std::to_string(g) + " has no CMA-ES state stored");
  // The base only seeds a fresh optimizer's mean; the loaded state replaces it.
  evo::CmaEsOptimizer optimizer(*setup, *layout, std::vector<double>(layout->size(), 0.0));
  if (Status s = optimizer.LoadState(*state); !s.ok())
    return MakeError(what + " generation " + std::to_string(g) + ": " + s.error().message);
  Json v = Json::object();
  v["run"] = run.name;
  v["run_id"] = run.id;
  v["kind"] = "cma_mean";
  v["genome"] = optimizer.MeanGenome();
  v["generation"] = g;
  v["sigma"] = optimizer.state().sigma();
  return v;
}

}  // namespace

Result<Json> BestDocument(store::Store& store, const std::string& run_key, const BestQuery& query) {
  auto run = store.FindRun(run_key);
  if (!run.ok()) return run.error();
  if (query.mean) return CmaMeanDocument(store, *run, query.generation);
  std::optional<store::BestRecord> chosen;
  if (query.generation) {
    const uint64_t g = *query.generation;
    auto generations = store.Generations(run->id);
    if (!generations.ok()) return generations.error();
    const store::GenerationRecord* found = FindGeneration(*generations, g);
    if (found == nullptr || found->state != store::GenerationState::kDone)
      return MakeError("run '" + run->name + "' has no completed generation " + std::to_string(g));
    auto individuals = store.Individuals(run->id, g);
    if (!individuals.ok()) return individuals.error();
    // Ties: the lowest index, as for the run's best.
    for (const store::IndividualRecord& i : *individuals) {
      if (!i.fitness || !std::isfinite(*i.fitness)) continue;
      if (!chosen || *i.fitness > chosen->fitness)
        chosen = store::BestRecord{g, i.index, *i.fitness, i.genome, i.episode_seed};
    }
    if (!chosen)
      return MakeError("run '" + run->name + "' generation " + std::to_string(g) +
                       " has no scored individual");
  } else {
    auto best = store.Best(run->id);
    if (!best.ok()) return best.error();
    if (!best->has_value())
      return MakeError("run '" + run->name + "' has no completed generation yet");
    chosen = **best;
  }
  const store::BestRecord& b = *chosen;
  Json genome = b.genome;
  Json v = Json::object();
  v["run"] = run->name;
  v["run_id"] = run->id;
  v["fitness"] = b.fitness;
  v["genome"] = std::move(genome);
  v["generation"] = b.generation;
  v["index"] = static_cast<uint64_t>(b.index);
  // A decimal string although the JSON library writes a uint64 exactly: seeds use all 64 bits,
  // and readers in JavaScript (the web pages, the viewer) round numbers above 2^53. The same
  // string as `evo-worker eval --json` and replay files print, so one can be passed to
  // --episode-seed as it is.
  v["episode_seed"] = std::to_string(b.episode_seed);
  // The luckiest draw when worlds change each generation (the steered 25 s runs' best claims
  // 4.56 m and walks 0.89 m in the suite): readers warn before anyone deploys it.
  v["noisy_fitness"] = RunStatusFromRecord(*run).noisy_fitness;
  return v;
}

Result<Json> HistoryDocument(store::Store& store, const std::string& run_key) {
  auto run = store.FindRun(run_key);
  if (!run.ok()) return run.error();
  auto generations = store.Generations(run->id);
  if (!generations.ok()) return generations.error();
  auto number = [](const std::optional<double>& v) { return v ? Json(*v) : Json(); };
  Json rows = Json::array();
  for (const store::GenerationRecord& g : *generations) {
    if (g.state != store::GenerationState::kDone) continue;
    Json row = Json::object();
    row["generation"] = g.generation;
    row["best"] = number(g.best);
    row["mean"] = number(g.mean);
    row["min"] = number(g.min);
    row["sigma"] = number(g.sigma);
    row["evaluations"] = g.evaluations;
    rows.push_back(std::move(row));
  }
  Json v = Json::object();
  v["run"] = run->name;
  v["run_id"] = run->id;
  v["generations"] = std::move(rows);
  return v;
}

std::string FormatStatus(const Json& doc) {
  std::string out;
  char line[512];
  // "best" is the run's best so far, "mean" the last completed generation's: a CMA-ES
  // generation's best falls and rises, and the question a glance at status answers is how
  // good the run got.
  std::snprintf(line, sizeof line, "%-4s %-24s %-9s %11s %12s %12s %11s %9s %9s\n", "run", "name",
                "state", "generation", "best", "mean", "evaluations", "evals/s", "to limit");
  out += line;
  if (const Json* runs = Member(doc, "runs"); runs && runs->is_array()) {
    for (const Json& r : *runs) {
      auto number = [&](const char* key) {
        const Json* v = Member(r, key);
        return v && v->is_number() ? static_cast<uint64_t>(v->get<double>()) : uint64_t{0};
      };
      const Progress progress =
          FormatProgress(number("generation"), number("max_generations"), number("evaluations"),
                         number("max_evaluations"), number("population"));
      std::snprintf(line, sizeof line, "%-4s %-24s %-9s %11s %12s %12s %11s %9s %9s\n",
                    Num(Member(r, "id"), "%.0f").c_str(), Str(Member(r, "name")).c_str(),
                    Str(Member(r, "state")).c_str(), progress.generation.c_str(),
                    Num(Member(r, "best_so_far")).c_str(), Num(Member(r, "mean_fitness")).c_str(),
                    progress.evaluations.c_str(),
                    Num(Member(r, "evals_per_second"), "%.1f").c_str(),
                    Duration(Member(r, "seconds_to_limit")).c_str());
      out += line;
      if (const Json* noisy = Member(r, "noisy_fitness");
          noisy && noisy->is_boolean() && noisy->get<bool>()) {
        out +=
            "     best: the luckiest draw over worlds drawn anew each generation, not what it "
            "walks (scripts/pick-gait picks a genome to deploy)\n";
      }
      if (const std::string error = Str(Member(r, "error")); !error.empty() && error != "-") {
        out += "     paused by failures: " + error + "\n     (evo-ctl resume " +
               Num(Member(r, "id"), "%.0f") + " retries once the cause is fixed)\n";
      }
    }
  }
  const Json* workers = Member(doc, "workers");
  const size_t n = workers && workers->is_array() ? workers->size() : 0;
  std::snprintf(line, sizeof line, "\n%zu worker%s attached\n", n, n == 1 ? "" : "s");
  out += line;
  if (n) {
    std::snprintf(line, sizeof line, "%-28s %-16s %9s %11s %9s %12s\n", "worker", "host",
                  "in flight", "evaluations", "evals/s", "last contact");
    out += line;
    for (const Json& w : *workers) {
      std::snprintf(line, sizeof line, "%-28s %-16s %9s %11s %9s %11ss\n",
                    Str(Member(w, "name")).c_str(), Str(Member(w, "host")).c_str(),
                    Num(Member(w, "in_flight"), "%.0f").c_str(),
                    Num(Member(w, "evaluations"), "%.0f").c_str(),
                    Num(Member(w, "evals_per_second"), "%.1f").c_str(),
                    Num(Member(w, "last_contact_seconds"), "%.1f").c_str());
      out += line;
    }
  }
  return out;
}

std::string FormatHistorySummary(const Json& doc) {
  const Json* rows = Member(doc, "generations");
  if (!rows || !rows->is_array() || rows->empty()) return "no completed generation yet\n";
  const Json& gens = *rows;
  auto num = [](const Json& row, const char* key) {
    const Json* v = Member(row, key);
    return v && v->is_number() ? v->get<double>() : std::nan("");
  };
  // Sparkline of the best so far per generation, at most 64 columns (a column is the best
  // over its slice of generations), scaled between the lowest and highest value shown.
  static const char* const kBlocks[] = {"\u2581", "\u2582", "\u2583", "\u2584",
                                        "\u2585", "\u2586", "\u2587", "\u2588"};
  const size_t columns = std::min<size_t>(64, gens.size());
  std::vector<double> col(columns, -INFINITY);
  double best_so_far = -INFINITY;
  for (size_t k = 0; k < gens.size(); ++k) {
    const double b = num(gens[k], "best");
    if (!std::isnan(b)) best_so_far = std::max(best_so_far, b);
    double& c = col[k * columns / gens.size()];
    c = std::max(c, best_so_far);
  }
  double lo = INFINITY, hi = -INFINITY;
  for (double c : col)
    if (std::isfinite(c)) lo = std::min(lo, c), hi = std::max(hi, c);
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "best fitness so far, generation 0 to %.0f (%.3g to %.3g):\n  ",
                num(gens.back(), "generation"), lo, hi);
  out += line;
  for (double c : col) {
    if (!std::isfinite(c)) {
      out += " ";
      continue;
    }
    const int level = hi > lo ? static_cast<int>(std::lround(7 * (c - lo) / (hi - lo))) : 7;
    out += kBlocks[std::clamp(level, 0, 7)];
  }
  out += "\n";
  std::snprintf(line, sizeof line, "  %10s %11s %10s %10s %9s\n", "generation", "evaluations",
                "best", "mean", "sigma");
  out += line;
  const size_t shown = std::min<size_t>(8, gens.size());
  double evaluations = 0;
  size_t next_row = 0;
  for (size_t k = 0, row = 0; k < gens.size(); ++k) {
    const double e = num(gens[k], "evaluations");
    if (!std::isnan(e)) evaluations += e;
    // Rows spread evenly, the last generation always shown.
    next_row = shown > 1 ? row * (gens.size() - 1) / (shown - 1) : gens.size() - 1;
    if (k != next_row) continue;
    ++row;
    auto cell = [](double v, const char* fmt) {
      char buf[32];
      if (std::isnan(v)) return std::string("-");
      std::snprintf(buf, sizeof buf, fmt, v);
      return std::string(buf);
    };
    std::snprintf(line, sizeof line, "  %10.0f %11.0f %10s %10s %9s\n", num(gens[k], "generation"),
                  evaluations, cell(num(gens[k], "best"), "%.4g").c_str(),
                  cell(num(gens[k], "mean"), "%.4g").c_str(),
                  cell(num(gens[k], "sigma"), "%.3g").c_str());
    out += line;
  }
  return out;
}

}  // namespace simloid::master
