#include "master/broker/master.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include <spdlog/spdlog.h>
#include <zmq_addon.hpp>

#include "common/genome/genome_layout.h"
#include "common/genome_file.h"
#include "common/json_io.h"
#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "common/wire.h"
#include "master/broker/status.h"
#include "simloid/build_info.h"

namespace simloid::master {
namespace {

// Error results in a row that pause a run; below kMaxAttempts, so no individual is given up
// because of a cause outside its genome.
constexpr uint32_t kErrorsBeforePause = 3;

using std::chrono::duration;
using std::chrono::duration_cast;
using std::chrono::milliseconds;

// Messages read per loop turn before dispatching and housekeeping get their turn.
constexpr int kMaxReadsPerTurn = 4096;
// Weight of the newest sample in the rate and episode-time averages.
constexpr double kEwmaWeight = 0.3;

bool BitEqual(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// How to log a peer's bad messages: the first few, then powers of two, so a flood of garbage
// cannot fill the disk with the log.
bool ShouldLog(uint64_t count) { return count <= 5 || (count & (count - 1)) == 0; }

std::string FormatFitness(double f) {
  if (std::isnan(f)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", f);
  return buf;
}

Result<std::vector<Gene>> LayoutFor(const Setup& setup) {
  auto genes = GenomeLayoutForSetup(setup);
  if (!genes.ok()) return genes.error();
  if (genes->empty()) {
    return MakeError("controller '" + setup.controller().type() +
                     "' has no genes: nothing to evolve (use sine or neural_oscillator)");
  }
  return genes;
}

}  // namespace

Master::Master(MasterOptions options, std::unique_ptr<store::Store> store)
    : options_(std::move(options)),
      store_(std::move(store)),
      socket_(ctx_, zmq::socket_type::router) {}

Master::~Master() {
  if (store_ && store_->in_transaction()) {
    if (Status s = CommitBatch(); !s.ok()) spdlog::error("{}", s.error().message);
  }
}

Result<std::unique_ptr<Master>> Master::Create(const MasterOptions& options) {
  auto store = store::Store::Open(options.db_path, store::Store::Mode::kReadWrite);
  if (!store.ok()) return store.error();
  std::unique_ptr<Master> m(new Master(options, std::move(*store)));
  if (Status s = m->LoadRuns(); !s.ok()) return s.error();
  if (Status s = m->Bind(); !s.ok()) return s.error();
  if (Status s = m->EnsureBatch(); !s.ok()) return s.error();
  m->Write(m->store_->SetMeta("endpoint", m->endpoint_));
  m->Write(m->store_->AddEvent(std::nullopt, "master_start",
                               std::string(build::kBuildId) + " at " + m->endpoint_));
  if (Status s = m->CommitBatch(); !s.ok()) return s.error();
  return m;
}

// Endpoints only this machine can reach: serving them without keys exposes nothing.
static bool IsLoopback(const std::string& endpoint) {
  for (const char* prefix :
       {"ipc://", "inproc://", "tcp://127.", "tcp://localhost:", "tcp://[::1]:"})
    if (endpoint.rfind(prefix, 0) == 0) return true;
  return false;
}

Status Master::Bind() {
  if (!options_.keys_dir.empty()) {
    const std::string secret = options_.keys_dir + "/server.key_secret";
    auto server = auth::ReadKeyFile(secret, true);
    if (!server.ok()) return server.error();
    keyring_ = std::make_shared<auth::KeyRing>(options_.keys_dir);
    auto zap = auth::ZapHandler::Start(ctx_, keyring_);
    if (!zap.ok()) return zap.error();
    zap_ = std::move(*zap);
    socket_.set(zmq::sockopt::curve_server, true);
    socket_.set(zmq::sockopt::curve_secretkey, server->secret_z85);
    socket_.set(zmq::sockopt::zap_domain, "simloid");
    spdlog::info("CURVE on: {} admitted keys in {}/workers and {}/operators", keyring_->Size(),
                 options_.keys_dir, options_.keys_dir);
  } else if (!IsLoopback(options_.bind)) {
    if (!options_.insecure) {
      return MakeError("refusing to listen on " + options_.bind +
                       " without keys: whoever reaches it could stop runs and submit results. "
                       "Give --keys DIR (made by `evo-ctl keygen --out DIR`), or --insecure on a "
                       "network where every host is trusted");
    }
    spdlog::warn(
        "listening on {} WITHOUT authentication (--insecure): any host that reaches "
        "it can submit results and pause, stop or change runs",
        options_.bind);
  }
  try {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::maxmsgsize, net::kTransportMaxMessageBytes);
    // Per connection (net::kMasterQueueLimit says why). A handshake not finished in 5 s is
    // dropped.
    socket_.set(zmq::sockopt::rcvhwm, net::kMasterQueueLimit);
    socket_.set(zmq::sockopt::sndhwm, net::kMasterQueueLimit);
    socket_.set(zmq::sockopt::handshake_ivl, 5000);
    socket_.bind(options_.bind);
    endpoint_ = net::ConnectableEndpoint(socket_.get(zmq::sockopt::last_endpoint));
  } catch (const zmq::error_t& e) {
    return MakeError("cannot listen on " + options_.bind + ": " + e.what());
  }
  return Status::Ok();
}

// --- Runs: loading, adding. ---

Status Master::LoadRuns() {
  auto runs = store_->Runs();
  if (!runs.ok()) return runs.error();
  if (Status s = EnsureBatch(); !s.ok()) return s;
  for (const store::RunRecord& r : *runs) {
    if (!r.live()) continue;
    if (Status s = LoadRun(r); !s.ok()) {
      // One unreadable run must not keep the others from resuming.
      spdlog::error("run {} '{}' cannot resume: {}", r.id, r.name, s.error().message);
      Write(store_->AddEvent(r.id, "error", s.error().message));
      continue;
    }
    Write(store_->AddEvent(r.id, "resume", "generation " + std::to_string(r.generation)));
    spdlog::info("run {} '{}': resuming at generation {} ({})", r.id, r.name, r.generation,
                 store::StateName(r.state));
  }
  return CommitBatch();
}

Status Master::LoadRun(const store::RunRecord& stored) {
  store::RunRecord record = stored;
  auto setup = ParseSetupText(record.setup_text, "run " + std::to_string(record.id));
  if (!setup.ok()) return setup.error();
  // A run added before files travelled with setups (schema < 5) names paths. Its files are
  // read now, once, as AddRun reads them, and it names them by hash from here on; the seeds
  // do not depend on the setup's hash, so its results keep their bits. Written to the file
  // only once the run has loaded.
  std::map<std::string, std::string> read_from_paths;
  if (SetupFileRefs(*setup).size() != SetupFileFields(*setup).size()) {
    auto files = BundleSetupFiles(*setup);
    if (!files.ok()) {
      return MakeError(files.error().message +
                       " (the run was added before setups carried "
                       "their files, so they are read from its paths when it resumes)");
    }
    read_from_paths = std::move(*files);
    for (const auto& [hash, content] : read_from_paths) {
      if (Status s = PutSetupFile(hash, content); !s.ok()) return s.error();
    }
    record.setup_text = SetupToText(*setup);
    record.setup_hash = SetupHash(*setup);
  }
  for (const std::string& h : SetupFileRefs(*setup)) {
    if (HasSetupFile(h)) continue;
    auto content = store_->File(h);
    if (!content.ok()) return content.error();
    if (Status s = PutSetupFile(h, std::move(*content)); !s.ok()) return s.error();
  }
  auto layout = LayoutFor(*setup);
  if (!layout.ok()) return layout.error();
  auto inds = store_->Individuals(record.id, record.generation);
  if (!inds.ok()) return inds.error();
  // The GA's generations have the population's size; CMA-ES's change with its restarts.
  if (inds->empty() || (setup->evolution().algorithm() == Evolution::GA &&
                        inds->size() != setup->evolution().population())) {
    return MakeError("generation " + std::to_string(record.generation) + " has " +
                     std::to_string(inds->size()) + " individuals, the setup says " +
                     std::to_string(setup->evolution().population()));
  }
  auto optimizer = evo::MakeOptimizer(*setup, *layout, {});
  if (!optimizer.ok()) return optimizer.error();
  auto state = store_->OptimizerState(record.id, record.generation);
  if (!state.ok()) return state.error();
  if (Status s = (*optimizer)->LoadState(*state); !s.ok())
    return MakeError("generation " + std::to_string(record.generation) + ": " + s.error().message);
  auto generations = store_->Generations(record.id);
  if (!generations.ok()) return generations.error();

  LiveRun run;
  run.record = record;
  run.setup = std::move(*setup);
  run.layout = std::move(*layout);
  run.optimizer = std::move(*optimizer);
  run.optimizer_state = std::move(*state);
  run.sigma = run.optimizer->Info().sigma;
  run.generation = record.generation;
  run.episode_seed = evo::EpisodeSeed(run.setup, run.generation);
  run.generation_started = Clock::now();
  run.generation_started_at = store::UnixNow();
  for (const auto& g : *generations)
    if (g.generation == record.generation) run.generation_started_at = g.started_at;
  std::vector<Scheduler::ItemStart> starts;
  for (const store::IndividualRecord& i : *inds) {
    Individual ind;
    ind.genome = i.genome;
    ind.worker = i.worker;
    ind.build_id = i.build_id;
    ind.state = i.status;
    if (i.status == store::ItemStatus::kDone) {
      ind.fitness = i.fitness.value_or(std::nan(""));
      // Durable results of this generation from before the restart count for it.
      if (i.origin != "survivor") ++run.generation_evaluations;
    } else if (i.status == store::ItemStatus::kFailed) {
      ind.fitness = std::nan("");
    } else {
      ++run.remaining;
    }
    starts.push_back({ind.state == Individual::State::kPending, i.attempts});
    run.individuals.push_back(std::move(ind));
  }
  if (!read_from_paths.empty()) {
    for (const auto& [hash, content] : read_from_paths) {
      if (Status s = store_->PutFile(hash, content); !s.ok()) return s.error();
    }
    if (Status s = store_->UpdateRunSetup(record.id, record.setup_text, record.setup_hash); !s.ok())
      return s.error();
    spdlog::warn(
        "run {} '{}': its setup named {} file(s) by path (added before schema 5); read "
        "them now, they travel by content from here on (setup {} -> {})",
        record.id, record.name, read_from_paths.size(), stored.setup_hash, record.setup_hash);
  }
  const int64_t id = record.id;
  scheduler_.AddRun(id, ModeOf(record.state), LimitsOf(run.setup));
  scheduler_.StartGeneration(id, run.generation, starts);
  setups_by_hash_[record.setup_hash] = record.setup_text;
  runs_[id] = std::move(run);
  served_.push_back(id);
  // All results durable but no transition: cannot happen (one transaction), except for a run
  // whose every individual was inherited; complete it now.
  if (runs_[id].remaining == 0) return CompleteGeneration(runs_[id]);
  return Status::Ok();
}

Result<std::vector<double>> Master::StartingGenome(const Setup& setup) {
  const Init& init = setup.evolution().init();
  std::vector<double> genome;
  if (init.type() == Init::GENOME_FILE) {
    auto g = IsFileRef(init.genome_file()) ? [&]() -> Result<std::vector<double>> {
      auto text = ReadSetupFile(init.genome_file(), "evolution.init.genome_file");
      if (!text.ok()) return text.error();
      return ParseGenomeText(*text,
                             "evolution.init.genome_file " + init.genome_file().substr(0, 19));
    }()
        : ReadGenomeFile(init.genome_file());
    if (!g.ok()) return g.error();
    genome = std::move(*g);
  } else if (init.type() == Init::RUN_BEST) {
    auto other = store_->FindRun(init.run());
    if (!other.ok()) return MakeError("evolution.init.run: " + other.error().message);
    auto best = store_->Best(other->id);
    if (!best.ok()) return best.error();
    if (!best->has_value()) {
      return MakeError("evolution.init.run: run '" + init.run() +
                       "' has no completed generation yet");
    }
    genome = (*best)->genome;
  } else {
    return genome;
  }
  auto lifted = LiftGenome(setup, init.from_harmonics(), genome);
  if (!lifted.ok()) return lifted.error();
  return std::move(*lifted);
}

Result<Master::AddedRun> Master::AddOrResumeRun(const Setup& given) {
  const std::string name = given.name().empty() ? "run" : given.name();
  const LiveRun* same_name = nullptr;
  for (const auto& [id, run] : runs_)
    if (run.record.name == name) same_name = &run;
  if (same_name == nullptr) {
    // The same setup again after its run finished would evolve the same bits once more under
    // the same name, and evo-ctl would then find the copy, not the run asked about.
    if (auto finished = FinishedRunWithSetup(name, given); !finished.ok()) {
      return finished.error();
    } else if (*finished) {
      return AddedRun{**finished, true, true};
    }
    auto id = AddRun(given);
    if (!id.ok()) return id.error();
    return AddedRun{*id, false};
  }
  // Compared as setups, with their files named by their contents as AddRun stores them: the
  // stored run's text read by this build, so a field added since (printed at its default)
  // does not tell the same setup from another.
  if (Status s = ValidateSetup(given, "setup"); !s.ok()) return s.error();
  Setup bundled = given;
  if (auto files = BundleSetupFiles(bundled); !files.ok()) return files.error();
  const store::RunRecord& r = same_name->record;
  if (SetupHash(bundled) == SetupHash(same_name->setup)) return AddedRun{r.id, true};
  return MakeError("run " + std::to_string(r.id) + " '" + name + "' in " + options_.db_path +
                   " is unfinished (" + store::StateName(r.state) + ", generation " +
                   std::to_string(r.generation) +
                   ") and its setup differs from this one (changed since, or another file): "
                   "resume it with `evo-master --db " +
                   options_.db_path + "` (no --setup; `evo-ctl --db " + options_.db_path +
                   " stop " + std::to_string(r.id) +
                   "` beside it ends it for good), or add this setup "
                   "as a run of another name (--set name=NEW)");
}

Result<std::optional<int64_t>> Master::FinishedRunWithSetup(const std::string& name,
                                                            const Setup& given) {
  auto runs = store_->Runs();
  if (!runs.ok()) return runs.error();
  std::optional<std::string> bundled_hash;
  // Newest first, as evo-ctl resolves a name.
  for (auto r = runs->rbegin(); r != runs->rend(); ++r) {
    if (r->name != name || r->state != store::RunState::kFinished) continue;
    if (!bundled_hash) {
      if (Status s = ValidateSetup(given, "setup"); !s.ok()) return s.error();
      Setup bundled = given;
      if (auto files = BundleSetupFiles(bundled); !files.ok()) return files.error();
      bundled_hash = SetupHash(bundled);
    }
    // Read by this build, as a resumed run's setup is compared.
    auto stored = ParseSetupText(r->setup_text, "run " + std::to_string(r->id));
    if (stored.ok() && SetupHash(*stored) == *bundled_hash) return std::optional<int64_t>(r->id);
  }
  return std::optional<int64_t>();
}

Result<int64_t> Master::AddRun(const Setup& given) {
  if (Status s = ValidateSetup(given, "setup"); !s.ok()) return s.error();
  // Every file the setup names is read now, once, and named by its hash from here on: the
  // run's setup text and hash cover the contents, and no worker reads a path of its own.
  Setup setup = given;
  auto files = BundleSetupFiles(setup);
  if (!files.ok()) return files.error();
  for (const auto& [hash, content] : *files) {
    if (Status s = PutSetupFile(hash, content); !s.ok()) return s.error();
  }
  auto layout = LayoutFor(setup);
  if (!layout.ok()) return layout.error();
  auto base = StartingGenome(setup);
  if (!base.ok()) return base.error();
  auto optimizer = evo::MakeOptimizer(setup, *layout, *base);
  if (!optimizer.ok()) return optimizer.error();
  auto population = (*optimizer)->Ask(0);
  if (!population.ok()) return population.error();

  store::RunRecord record;
  record.name = setup.name().empty() ? "run" : setup.name();
  record.setup_text = SetupToText(setup);
  record.setup_hash = SetupHash(setup);
  record.seed = setup.seed();
  record.created_at = store::UnixNow();
  record.algorithm = evo::AlgorithmName(setup.evolution());

  // The run, its generation 0 and its start event: one transaction.
  if (Status s = EnsureBatch(); !s.ok()) return s.error();
  for (const auto& [hash, content] : *files) {
    if (Status s = store_->PutFile(hash, content); !s.ok()) return s.error();
  }
  auto id = store_->AddRun(record);
  if (!id.ok()) return id.error();
  record.id = *id;

  LiveRun run;
  run.record = record;
  run.setup = setup;
  run.layout = std::move(*layout);
  run.optimizer = std::move(*optimizer);
  const int64_t run_id = *id;
  scheduler_.AddRun(run_id, ModeOf(record.state), LimitsOf(setup));
  setups_by_hash_[record.setup_hash] = record.setup_text;
  runs_[run_id] = std::move(run);
  served_.push_back(run_id);
  if (Status s = StartGeneration(runs_[run_id], 0, std::move(*population)); !s.ok())
    return s.error();
  Write(store_->AddEvent(run_id, "start",
                         std::string(record.algorithm) + ", population " +
                             std::to_string(runs_[run_id].individuals.size()) + ", " +
                             std::to_string(runs_[run_id].layout.size()) + " genes"));
  if (Status s = CommitBatch(); !s.ok()) return s.error();
  spdlog::info("run {} '{}': added ({}, {} individuals, {} genes, seed {})", run_id, record.name,
               record.algorithm, runs_[run_id].individuals.size(), runs_[run_id].layout.size(),
               setup.seed());
  return run_id;
}

// --- Generations. ---

Status Master::StartGeneration(LiveRun& run, uint64_t generation,
                               std::vector<evo::Individual> next) {
  run.generation = generation;
  run.record.generation = generation;
  run.episode_seed = evo::EpisodeSeed(run.setup, generation);
  run.generation_started = Clock::now();
  run.generation_started_at = store::UnixNow();
  run.generation_evaluations = 0;
  run.individuals.clear();
  run.remaining = 0;
  run.dirty = true;
  // What this generation was asked from: with it, Tell and the next Ask repeat after a crash.
  run.optimizer_state = run.optimizer->SaveState();
  const evo::OptimizerInfo info = run.optimizer->Info();
  if (info.restarts > run.record.restarts) {
    Write(store_->AddEvent(run.record.id, "restart",
                           "restart " + std::to_string(info.restarts) + " at generation " +
                               std::to_string(generation) + " after " + info.restart_reason + ", " +
                               std::to_string(next.size()) + " individuals"));
    spdlog::info("run {} '{}': restart {} after {} ({} individuals)", run.record.id,
                 run.record.name, info.restarts, info.restart_reason, next.size());
  }
  run.sigma = info.sigma;
  run.record.sigma = info.sigma;
  run.record.restarts = info.restarts;

  store::GenerationRecord g;
  g.generation = generation;
  g.started_at = run.generation_started_at;
  g.optimizer_state = run.optimizer_state;
  g.sigma = run.sigma;
  Write(store_->PutGeneration(run.record.id, g));
  std::vector<Scheduler::ItemStart> starts(next.size());
  for (uint32_t k = 0; k < next.size(); ++k) {
    evo::Individual& src = next[k];
    store::IndividualRecord rec;
    rec.index = k;
    rec.genome = src.genome;
    rec.origin = evo::OriginName(src.origin);
    rec.parent_a = src.parent_a;
    rec.parent_b = src.parent_b;
    rec.mutated = src.mutated;
    rec.episode_seed = run.episode_seed;
    Individual ind;
    ind.genome = std::move(src.genome);
    if (src.inherited_fitness) {
      // A survivor: same genome, same episode seed, so its fitness still holds.
      ind.state = std::isnan(*src.inherited_fitness) ? Individual::State::kFailed
                                                     : Individual::State::kDone;
      ind.fitness = *src.inherited_fitness;
      rec.status = ind.state;
      rec.fitness = *src.inherited_fitness;
    } else {
      ++run.remaining;
    }
    starts[k].open = ind.state == Individual::State::kPending;
    Write(store_->InsertIndividual(run.record.id, generation, rec));
    run.individuals.push_back(std::move(ind));
  }
  scheduler_.StartGeneration(run.record.id, generation, starts);
  return fatal_ ? Status(*fatal_) : Status::Ok();
}

Status Master::CompleteGeneration(LiveRun& run) {
  // A loop, not recursion: with selection == population nothing is re-evaluated and
  // generations complete back to back.
  while (run.remaining == 0 && run.live()) {
    std::vector<double> fitness;
    std::vector<std::vector<double>> genomes;
    for (const Individual& i : run.individuals) {
      fitness.push_back(i.state == Individual::State::kDone ? i.fitness : std::nan(""));
      genomes.push_back(i.genome);
    }
    const evo::GenerationStats stats = evo::Summarize(fitness);
    const double seconds = duration<double>(Clock::now() - run.generation_started).count();
    const double rate = seconds > 0 ? run.generation_evaluations / seconds : 0;
    if (run.generation_evaluations > 0) {
      run.record.evals_per_second =
          run.record.evals_per_second == 0
              ? rate
              : kEwmaWeight * rate + (1 - kEwmaWeight) * run.record.evals_per_second;
    }
    store::GenerationRecord g;
    g.generation = run.generation;
    g.state = store::GenerationState::kDone;
    if (stats.scored) {
      g.best = stats.best;
      g.mean = stats.mean;
      g.min = stats.min;
      g.best_index = stats.best_index;
    }
    g.evaluations = run.generation_evaluations;
    g.started_at = run.generation_started_at;
    g.finished_at = store::UnixNow();
    g.optimizer_state = run.optimizer_state;
    g.sigma = run.sigma;
    Write(store_->PutGeneration(run.record.id, g));
    run.record.best_fitness = g.best;
    if (g.best && (!run.record.best_so_far || *g.best > *run.record.best_so_far))
      run.record.best_so_far = g.best;
    run.record.mean_fitness = g.mean;
    run.dirty = true;
    spdlog::info("run {} '{}' gen {}: best {} mean {} min {}{} ({:.0f} evals/s)", run.record.id,
                 run.record.name, run.generation, FormatFitness(stats.best),
                 FormatFitness(stats.mean), FormatFitness(stats.min),
                 run.sigma ? " sigma " + FormatFitness(*run.sigma) : std::string(), rate);

    const evo::StopReason stop = evo::StopAfter(run.setup.evolution(), run.generation, stats.best);
    if (stop != evo::StopReason::kNone) {
      Write(SetRunState(run, store::RunState::kFinished, evo::StopReasonName(stop)));
      break;
    }
    run.optimizer->Tell(run.generation, genomes, fitness);
    if (const std::string why = run.optimizer->Stop(); !why.empty()) {
      Write(SetRunState(run, store::RunState::kFinished, why));
      break;
    }
    auto next = run.optimizer->Ask(run.generation + 1);
    if (!next.ok()) {
      // A defect of the optimizer, not of the network: this run ends, the master serves on.
      spdlog::error("run {} '{}': {}", run.record.id, run.record.name, next.error().message);
      Write(SetRunState(run, store::RunState::kFinished, "error"));
      break;
    }
    if (Status s = StartGeneration(run, run.generation + 1, std::move(*next)); !s.ok()) return s;
  }
  return fatal_ ? Status(*fatal_) : Status::Ok();
}

Status Master::SetRunState(LiveRun& run, store::RunState state, const std::string& reason) {
  run.record.state = state;
  if (state == store::RunState::kRunning) {
    // A resume retries: the failing streak starts over.
    run.errors_in_a_row = 0;
    run.first_error.clear();
    run.record.error.clear();
  }
  run.dirty = true;
  scheduler_.SetMode(run.record.id, ModeOf(state));
  if (!run.record.live()) {
    run.record.finished_at = store::UnixNow();
    run.record.stop_reason = reason;
    spdlog::info("run {} '{}': {} ({}) after generation {}", run.record.id, run.record.name,
                 store::StateName(state), reason, run.generation);
  }
  // The event kinds are the state names, except that running again is a "resume".
  Write(store_->AddEvent(run.record.id,
                         state == store::RunState::kRunning ? "resume" : store::StateName(state),
                         reason));
  return fatal_ ? Status(*fatal_) : Status::Ok();
}

// --- The batch (group commit). ---

void Master::Write(const Status& s) {
  if (!s.ok() && !fatal_) {
    spdlog::critical("database write failed: {}", s.error().message);
    fatal_ = s.error();
  }
}

Status Master::EnsureBatch() {
  if (store_->in_transaction()) return Status::Ok();
  batch_opened_ = Clock::now();
  batch_results_ = 0;
  Status s = store_->Begin();
  Write(s);
  return s;
}

Status Master::CommitBatch() {
  if (!store_->in_transaction()) return Status::Ok();
  if (fatal_) {
    store_->Rollback();
    return *fatal_;
  }
  for (auto& [id, run] : runs_) {
    if (!run.dirty) continue;
    Write(store_->UpdateRun(run.record));
    run.dirty = false;
  }
  const auto commit_started = Clock::now();
  if (Status s = store_->Commit(); !s.ok()) {
    Write(s);
    return s;
  }
  if (options_.metrics)
    options_.metrics->ObserveCommit(duration<double>(Clock::now() - commit_started).count());
  // Durable now: tell the workers.
  for (auto& [id, peer] : peers_) {
    if (peer.acks.empty()) continue;
    wire::Envelope e;
    for (const wire::ItemKey& k : peer.acks) *e.mutable_ack()->add_keys() = k;
    peer.acks.clear();
    Send(id, e);
  }
  batch_results_ = 0;
  // Finished runs leave memory once their final state is durable.
  for (auto it = runs_.begin(); it != runs_.end();) {
    if (!it->second.live()) {
      // Its leases go too: their results would be stale anyway.
      scheduler_.RemoveRun(it->first);
      ended_gauges_.push_back(RunGaugesOf(it->second));
      it = runs_.erase(it);
    } else {
      ++it;
    }
  }
  return Status::Ok();
}

// --- Messages. ---

void Master::Send(const std::string& peer, const wire::Envelope& e) {
  const std::string bytes = net::Encode(e);
  try {
    socket_.send(zmq::buffer(peer), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    socket_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  } catch (const zmq::error_t& err) {
    spdlog::warn("send to peer {} failed: {}", net::PeerName(peer), err.what());
  }
  auto it = peers_.find(peer);
  if (it != peers_.end()) it->second.last_sent = Clock::now();
}

void Master::Receive() {
  for (int n = 0; n < kMaxReadsPerTurn; ++n) {
    std::vector<zmq::message_t> frames;
    zmq::recv_result_t got;
    try {
      got = zmq::recv_multipart(socket_, std::back_inserter(frames), zmq::recv_flags::dontwait);
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) spdlog::warn("receive failed: {}", e.what());
      return;
    }
    if (!got) return;
    const std::string peer = frames.empty() ? std::string() : frames[0].to_string();
    auto bad = [&](const std::string& why) { BadInput(peer, why); };
    if (frames.size() != 2) {
      bad("message of " + std::to_string(frames.size() - 1) + " frames, expected 1");
      continue;
    }
    uint32_t version = 0;
    auto e = net::Decode(frames[1].data(), frames[1].size(), &version);
    if (!e.ok()) {
      bad(e.error().message);
      if (version != 0 && version != net::kProtocolVersion) {
        wire::Envelope reject;
        reject.mutable_reject()->set_reason(e.error().message);
        reject.mutable_reject()->set_master_version(net::kProtocolVersion);
        Send(peer, reject);
      }
      continue;
    }
    if (keyring_ && !Authorized(peer, frames[1], *e)) continue;
    auto it = peers_.find(peer);
    if (it != peers_.end()) it->second.last_heard = Clock::now();  // any message is a heartbeat
    try {
      Handle(peer, *e);
    } catch (const std::exception& ex) {
      // A last guard: a daemon must not die on network input. Inputs are checked before they
      // change anything, so an exception here is a bug to fix, logged with the peer.
      bad(std::string("message raised ") + ex.what());
    }
  }
}

bool Master::Authorized(const std::string& peer, zmq::message_t& frame, const wire::Envelope& e) {
  // Set by our ZAP handler when the connection was admitted (common/auth/zap.h).
  std::optional<auth::Admitted> who;
  try {
    who = auth::ParseUserId(frame.gets("User-Id"));
  } catch (const zmq::error_t&) {
  }
  // Checked per message, so a key file removed takes effect on connections already open.
  if (!who || !keyring_->StillAdmitted(*who)) {
    BadInput(peer, (who ? auth::MakeUserId(*who) : std::string("?")) + ": key no longer admitted");
    if (peers_.count(peer)) DropPeer(peer, "its key was removed");
    return false;
  }
  if (e.has_control_request() && who->role != auth::Role::kOperator) {
    const auto command = e.control_request().command();
    if (command != wire::ControlRequest::STATUS && command != wire::ControlRequest::BEST &&
        command != wire::ControlRequest::HISTORY) {
      spdlog::warn("{} asked to {} run '{}': refused, control needs an operator key",
                   auth::MakeUserId(*who), wire::ControlRequest::Command_Name(command),
                   e.control_request().run());
      wire::Envelope reply;
      reply.mutable_control_reply()->set_id(e.control_request().id());
      reply.mutable_control_reply()->set_ok(false);
      reply.mutable_control_reply()->set_error(
          "permission denied: " + wire::ControlRequest::Command_Name(command) +
          " needs an operator key (keys/operators/ on the master); this is " +
          auth::MakeUserId(*who));
      Send(peer, reply);
      return false;
    }
  }
  return true;
}

void Master::BadInput(const std::string& peer, const std::string& why) {
  // Counters per peer, forgotten wholesale past kMaxTrackedBadPeers: routing ids are fresh for
  // every connection, so a crowd of one-message connections must not grow this map for good.
  if (bad_messages_.size() >= kMaxTrackedBadPeers && !bad_messages_.count(peer))
    bad_messages_.clear();
  const uint64_t count = ++bad_messages_[peer];
  // The kind of complaint: its words before the first number or parenthesis.
  const std::string kind = why.substr(0, why.find_first_of("0123456789("));
  if (!ShouldLog(count) || !LogAllowed(kind)) return;
  spdlog::warn("peer {}: {}; dropped ({} from it so far)", net::PeerName(peer), why, count);
}

bool Master::LogAllowed(const std::string& kind) {
  const auto now = Clock::now();
  if (now - bad_window_ >= std::chrono::seconds(1)) {
    if (bad_suppressed_ > 0)
      spdlog::warn("{} more lines about bad input or unproven sessions left out in the last second",
                   bad_suppressed_);
    bad_window_ = now;
    bad_lines_in_window_ = 0;
    bad_suppressed_ = 0;
    bad_kinds_in_window_.clear();
  }
  // A few lines of each kind, so a flood of one kind cannot hide the first of another.
  int& of_kind = bad_kinds_in_window_[kind];
  if (bad_lines_in_window_ >= kBadInputLinesPerSecond || of_kind >= kBadInputLinesPerKind) {
    ++bad_suppressed_;
    return false;
  }
  ++bad_lines_in_window_;
  ++of_kind;
  return true;
}

void Master::Handle(const std::string& peer, const wire::Envelope& e) {
  const bool known = peers_.count(peer) > 0;
  switch (e.body_case()) {
    case wire::Envelope::kHello: HandleHello(peer, e.hello()); return;
    case wire::Envelope::kControlRequest: HandleControl(peer, e.control_request()); return;
    case wire::Envelope::kResult:
      // Only a session's own leases complete: a stranger (or a session the master forgot)
      // is told to say hello, and resends after its Welcome.
      if (known) HandleResult(peer, e.result());
      break;
    case wire::Envelope::kSetupRequest: {
      wire::Envelope reply;
      auto it = setups_by_hash_.find(e.setup_request().hash());
      reply.mutable_setup_reply()->set_hash(e.setup_request().hash());
      if (it != setups_by_hash_.end()) {
        reply.mutable_setup_reply()->set_text(it->second);
        // The files travel with the setup (each registered when its run was added or loaded).
        auto parsed = ParseSetupText(it->second, "setup " + it->first);
        for (const std::string& h :
             parsed.ok() ? SetupFileRefs(*parsed) : std::vector<std::string>{}) {
          auto content = ReadSetupFile(FileRef(h), "setup " + it->first);
          if (!content.ok()) continue;  // the worker reports the missing file
          auto* f = reply.mutable_setup_reply()->add_files();
          f->set_sha256(h);
          f->set_content(std::move(*content));
        }
      }
      Send(peer, reply);
      break;
    }
    case wire::Envelope::kCredit:
      if (known) scheduler_.AddCredit(peer, e.credit().n());
      break;
    case wire::Envelope::kGoodbye:
      if (known) HandleGoodbye(peer, e.goodbye());
      return;  // never answer a goodbye with rehello
    case wire::Envelope::kHeartbeat: break;
    default:
      BadInput(peer, "unexpected message type " + std::to_string(static_cast<int>(e.body_case())));
      return;
  }
  if (!known) {
    wire::Envelope r;
    r.mutable_rehello();
    Send(peer, r);
  }
}

void Master::HandleHello(const std::string& id, const wire::Hello& hello) {
  if (peers_.count(id)) DropPeer(id, "said hello again");
  Peer& p = peers_[id];
  p.id = id;
  p.name = hello.name().empty() ? net::PeerName(id) : hello.name();
  p.host = hello.host();
  p.build_id = hello.build_id();
  p.pid = hello.pid();
  p.cores = hello.cores();
  const bool proven = proven_names_.count(p.name) > 0;
  Reissued(scheduler_.Open(id, proven, hello.credit()));
  p.last_heard = p.last_sent = Clock::now();
  p.first_seen = store::UnixNow();
  if (proven || LogAllowed("attached"))
    spdlog::info("worker {} attached ({} pid {}, {}, credit {})", p.name, p.host, p.pid, p.build_id,
                 scheduler_.credit(id));
  wire::Envelope w;
  w.mutable_welcome()->set_build_id(build::kBuildId);
  w.mutable_welcome()->set_heartbeat_ms(static_cast<uint32_t>(net::kHeartbeatInterval.count()));
  w.mutable_welcome()->set_liveness(net::kHeartbeatLiveness);
  Send(id, w);
  // A row per name, and only for names that did work: a crowd of hellos writes nothing.
  if (proven && EnsureBatch().ok()) Write(TouchWorker(p, true));
}

Status Master::TouchWorker(const Peer& p, bool attached) {
  store::WorkerRecord w;
  w.name = p.name;
  w.host = p.host;
  w.build_id = p.build_id;
  w.pid = p.pid;
  w.cores = p.cores;
  w.first_seen = p.first_seen;
  w.last_seen = store::UnixNow();
  w.evaluations = p.evaluations;
  w.evals_per_second = p.rate;
  w.attached = attached;
  return store_->PutWorker(w);
}

void Master::HandleResult(const std::string& peer_id, const wire::Result& r) {
  auto pit = peers_.find(peer_id);
  Peer* peer = pit == peers_.end() ? nullptr : &pit->second;
  const WorkKey key{static_cast<int64_t>(r.key().run()), r.key().generation(), r.key().index()};
  const bool leased = scheduler_.Holds(peer_id, key);
  // This peer's lease on the item ends, whatever the result says, and its credit comes back;
  // at the end, once the outcome is known, so that an accepted item is not re-queued in between.
  struct LeaseEndsAtEnd {
    Master* m;
    const std::string& id;
    WorkKey key;
    uint32_t credit;
    ~LeaseEndsAtEnd() {
      std::vector<ItemChange> changes;
      if (auto c = m->scheduler_.EndLease(id, key, credit)) changes.push_back(*c);
      m->Reissued(changes);
    }
  } lease_ends{this, peer_id, key, r.credit()};
  if (!EnsureBatch().ok()) return;
  auto ack = [&] {
    if (peer) peer->acks.push_back(r.key());
  };
  if (!leased) {
    // Not this session's item (never leased to it, or its lease expired or was re-issued):
    // it must not complete it, nor be compared with it. Acked, so the worker forgets it.
    Rejected("not_leased");
    ack();
    return;
  }
  const bool finite = std::isfinite(r.fitness()) && std::fabs(r.fitness()) <= kMaxAbsFitness &&
                      std::isfinite(r.wall_seconds()) && r.wall_seconds() >= 0 &&
                      r.wall_seconds() <= kMaxEpisodeSeconds && std::isfinite(r.sim_seconds()) &&
                      r.sim_seconds() >= 0 && r.sim_seconds() <= kMaxEpisodeSeconds;
  if (r.error().empty() && !finite) {
    char why[160];
    std::snprintf(why, sizeof why, "%s: result out of range (fitness %g, wall %g s, sim %g s)",
                  net::KeyName(r.key()).c_str(), r.fitness(), r.wall_seconds(), r.sim_seconds());
    BadInput(peer_id, why);
    Rejected("non_finite");
    ack();
    return;  // the lease release re-queues it
  }
  auto rit = runs_.find(static_cast<int64_t>(r.key().run()));
  if (rit == runs_.end() || !rit->second.live() || r.key().generation() != rit->second.generation ||
      r.key().index() >= rit->second.individuals.size()) {
    if (rit != runs_.end()) {
      ++rit->second.record.stale;
      rit->second.dirty = true;
    }
    Rejected("stale");
    ack();
    return;
  }
  LiveRun& run = rit->second;
  Individual& ind = run.individuals[r.key().index()];
  const std::string worker = peer ? peer->name : net::PeerName(peer_id);
  const std::string build = peer ? peer->build_id : std::string("?");

  if (!r.error().empty()) {
    // Counted as an attempt; the lease release re-queues it.
    spdlog::warn("{} on {}: episode failed: {}", worker, net::KeyName(r.key()), r.error());
    Rejected("episode_error");
    // Episodes that cannot run (the robot does not load, a keyframe file does not parse...)
    // would otherwise fail every individual and "finish" the run: after a few in a row, and
    // before any individual is given up (kMaxAttempts), the run pauses with the first error.
    if (run.errors_in_a_row++ == 0) run.first_error = worker + ": " + r.error();
    if (run.errors_in_a_row >= kErrorsBeforePause && run.active()) {
      run.record.error = run.first_error;
      spdlog::error("run {} '{}': paused after {} failed episodes in a row; first: {}",
                    run.record.id, run.record.name, run.errors_in_a_row, run.first_error);
      Write(SetRunState(run, store::RunState::kPaused, "failing"));
      if (EnsureBatch().ok()) Write(store_->AddEvent(run.record.id, "error", run.first_error));
    }
    ack();
    return;
  }
  run.errors_in_a_row = 0;  // episodes run again
  if (ind.state != Individual::State::kPending) {
    ++run.record.duplicates;
    run.dirty = true;
    if (!BitEqual(ind.fitness, r.fitness())) {
      char detail[512];
      std::snprintf(detail, sizeof detail,
                    "%s: fitness %.17g from %s (build %s) vs %.17g from %s (build %s)",
                    net::KeyName(r.key()).c_str(), ind.fitness, ind.worker.c_str(),
                    ind.build_id.c_str(), r.fitness(), worker.c_str(), build.c_str());
      spdlog::warn("nondeterminism: {}", detail);
      Write(store_->AddEvent(run.record.id, "nondeterminism", detail));
    }
    Rejected("duplicate");
    ack();
    return;
  }

  // The first result: it counts.
  ind.state = Individual::State::kDone;
  ind.fitness = r.fitness();
  ind.worker = worker;
  ind.build_id = build;
  scheduler_.Complete(key, r.wall_seconds());
  store::IndividualRecord rec;
  rec.index = r.key().index();
  rec.status = store::ItemStatus::kDone;
  rec.fitness = r.fitness();
  rec.attempts = std::max(scheduler_.attempts(key), 1u);
  rec.worker = worker;
  rec.build_id = build;
  rec.abort_reason = r.aborted() ? r.abort_reason() : std::string();
  rec.steps = r.steps();
  rec.sim_seconds = r.sim_seconds();
  rec.wall_seconds = r.wall_seconds();
  rec.finished_at = store::UnixNow();
  rec.episode_fitness.assign(r.episode_fitness().begin(), r.episode_fitness().end());
  Write(store_->UpdateIndividualResult(run.record.id, run.generation, rec));
  ++batch_results_;
  ++run.record.evaluations;
  ++run.generation_evaluations;
  ++total_evaluations_;
  if (options_.metrics) options_.metrics->AddEvaluation();
  if (!scheduler_.proven(peer_id) && proven_names_.size() < kMaxProvenNames) {
    proven_names_.insert(peer->name);
    scheduler_.Prove(peer_id);
    Write(TouchWorker(*peer, true));
  }
  run.dirty = true;
  if (peer) {
    ++peer->evaluations;
    ++peer->window_evaluations;
  }
  ack();
  --run.remaining;
  if (run.remaining == 0) {
    IgnoreError(CompleteGeneration(run), "its only error is fatal_, which already ends Run()");
  }
}

void Master::HandleGoodbye(const std::string& id, const wire::Goodbye& goodbye) {
  Peer& p = peers_[id];
  spdlog::info("worker {} detached ({} items returned)", p.name, goodbye.returned_size());
  DropPeer(id, "");
}

void Master::DropPeer(const std::string& id, const std::string& why) {
  auto it = peers_.find(id);
  if (it == peers_.end()) return;
  const bool proven = scheduler_.proven(id);
  if (!why.empty() && (proven || LogAllowed("dropped")))
    spdlog::warn("worker {}: {}; its {} items go back to the queue", it->second.name, why,
                 scheduler_.held(id));
  Reissued(scheduler_.Close(id));
  if (proven && EnsureBatch().ok()) Write(TouchWorker(it->second, false));
  // Acks still owed are dropped with the peer: a worker that left no longer resends.
  peers_.erase(it);
}

void Master::HandleControl(const std::string& peer, const wire::ControlRequest& req) {
  wire::Envelope reply;
  wire::ControlReply* r = reply.mutable_control_reply();
  r->set_id(req.id());
  r->set_ok(true);
  switch (req.command()) {
    case wire::ControlRequest::STATUS: r->set_json(DumpJson(StatusJson(), -1)); break;
    case wire::ControlRequest::BEST:
    case wire::ControlRequest::HISTORY: {
      // Ended runs too: the database, not runs_, knows every run the file holds.
      BestQuery query;
      query.mean = req.mean();
      if (req.has_generation()) query.generation = req.generation();
      auto doc = req.command() == wire::ControlRequest::BEST
                     ? BestDocument(*store_, req.run(), query)
                     : HistoryDocument(*store_, req.run());
      if (doc.ok()) {
        r->set_json(DumpJson(*doc, -1));
      } else {
        r->set_ok(false);
        r->set_error(doc.error().message);
      }
      break;
    }
    case wire::ControlRequest::SET: {
      LiveRun* run = FindRun(req.run());
      auto changed =
          run ? ChangeParameters(*run, {req.assignments().begin(), req.assignments().end()})
              : Result<std::string>(
                    MakeError("no unfinished run named or numbered '" + req.run() + "'"));
      if (changed.ok()) {
        r->set_summary(*changed);
      } else {
        r->set_ok(false);
        r->set_error(changed.error().message);
      }
      break;
    }
    case wire::ControlRequest::PAUSE:
    case wire::ControlRequest::RESUME:
    case wire::ControlRequest::STOP: {
      LiveRun* run = FindRun(req.run());
      if (!run) {
        r->set_ok(false);
        r->set_error("no unfinished run named or numbered '" + req.run() + "'");
        break;
      }
      if (!EnsureBatch().ok()) {
        r->set_ok(false);
        r->set_error("database unavailable");
        break;
      }
      const store::RunState state =
          req.command() == wire::ControlRequest::PAUSE    ? store::RunState::kPaused
          : req.command() == wire::ControlRequest::RESUME ? store::RunState::kRunning
                                                          : store::RunState::kStopped;
      if (run->record.state != state) Write(SetRunState(*run, state, "command"));
      spdlog::info("run {} '{}': {} on command", run->record.id, run->record.name,
                   store::StateName(state));
      // The change is durable before the reply says so.
      if (Status s = CommitBatch(); !s.ok()) {
        r->set_ok(false);
        r->set_error(s.error().message);
      } else {
        r->set_summary("run " + std::to_string(run->record.id) + " '" + run->record.name +
                       "': " + store::StateName(state));
      }
      if (state == store::RunState::kRunning) Dispatch();
      break;
    }
    default: r->set_ok(false); r->set_error("unknown command");
  }
  Send(peer, reply);
}

Result<std::string> Master::ChangeParameters(LiveRun& run,
                                             const std::vector<std::string>& assignments) {
  auto changed = evo::ChangeDuringRun(run.setup, assignments);
  if (!changed.ok()) return changed.error();
  // The optimizer goes on from its stored state under the changed parameters.
  auto optimizer = evo::MakeOptimizer(*changed, run.layout, {});
  if (!optimizer.ok()) return optimizer.error();
  if (Status s = (*optimizer)->LoadState(run.optimizer_state); !s.ok()) return s.error();
  if (Status s = EnsureBatch(); !s.ok()) return MakeError("database unavailable");
  std::string detail = "from generation " + std::to_string(run.generation + 1) + ":";
  for (const std::string& a : assignments) detail += " " + a;
  run.setup = std::move(*changed);
  scheduler_.SetLimits(run.record.id, LimitsOf(run.setup));
  run.optimizer = std::move(*optimizer);
  run.record.setup_text = SetupToText(run.setup);
  run.record.setup_hash = SetupHash(run.setup);
  // Items already out name the old hash; both texts stay servable.
  setups_by_hash_[run.record.setup_hash] = run.record.setup_text;
  Write(store_->UpdateRunSetup(run.record.id, run.record.setup_text, run.record.setup_hash));
  Write(store_->AddEvent(run.record.id, "parameter_change", detail));
  // Durable before the reply says so, and before the next generation is bred with it.
  if (Status s = CommitBatch(); !s.ok()) return s.error();
  spdlog::info("run {} '{}': parameters changed {}", run.record.id, run.record.name, detail);
  return "run " + std::to_string(run.record.id) + " '" + run.record.name + "': " + detail;
}

Master::LiveRun* Master::FindRun(const std::string& key) {
  if (const std::optional<int64_t> number = store::ParseRunNumber(key)) {
    auto it = runs_.find(*number);
    if (it != runs_.end()) return &it->second;
  }
  LiveRun* found = nullptr;
  for (auto& [id, run] : runs_)
    if (run.record.name == key) found = &run;  // the newest of that name
  return found;
}

// --- Dispatch, leases. ---

Scheduler::Limits Master::LimitsOf(const Setup& setup) {
  return {setup.task().wall_limit_seconds(), setup.evaluation().episodes()};
}

RunMode Master::ModeOf(store::RunState state) {
  switch (state) {
    case store::RunState::kRunning: return RunMode::kRunning;
    case store::RunState::kPaused: return RunMode::kPaused;
    default: return RunMode::kEnded;
  }
}

void Master::Reissued(const std::vector<ItemChange>& changes) {
  for (const ItemChange& c : changes) {
    auto r = runs_.find(c.key.run);
    // A generation completed by an earlier change of this list is past.
    if (r == runs_.end() || r->second.generation != c.key.generation) continue;
    LiveRun& run = r->second;
    if (!EnsureBatch().ok()) return;
    if (!c.failed) {
      Write(store_->UpdateAttempts(run.record.id, run.generation, c.key.index, c.attempts));
      continue;
    }
    Individual& ind = run.individuals[c.key.index];
    ind.state = Individual::State::kFailed;
    ind.fitness = std::nan("");
    store::IndividualRecord rec;
    rec.index = c.key.index;
    rec.status = store::ItemStatus::kFailed;
    rec.attempts = c.attempts;
    rec.finished_at = store::UnixNow();
    Write(store_->UpdateIndividualResult(run.record.id, run.generation, rec));
    const std::string detail = "gen " + std::to_string(run.generation) + " #" +
                               std::to_string(c.key.index) + ": no result after " +
                               std::to_string(c.attempts) + " attempts";
    spdlog::error("run {} '{}': {}", run.record.id, run.record.name, detail);
    Write(store_->AddEvent(run.record.id, "failed", detail));
    --run.remaining;
    if (run.remaining == 0) {
      IgnoreError(CompleteGeneration(run), "its only error is fatal_, which already ends Run()");
    }
  }
}

void Master::SendWork(const Assignment& a) {
  auto r = runs_.find(a.key.run);
  if (r == runs_.end()) return;  // cannot happen: the scheduler serves runs_ only
  const LiveRun& run = r->second;
  const Individual& ind = run.individuals[a.key.index];
  wire::Envelope e;
  wire::Work* w = e.mutable_work();
  w->mutable_key()->set_run(static_cast<uint64_t>(a.key.run));
  w->mutable_key()->set_generation(a.key.generation);
  w->mutable_key()->set_index(a.key.index);
  w->set_attempt(a.attempt);
  w->mutable_genome()->Add(ind.genome.begin(), ind.genome.end());
  w->set_setup_hash(run.record.setup_hash);
  w->set_episode_seed(run.episode_seed);
  w->set_lease_ms(static_cast<uint32_t>(std::min<int64_t>(a.lease.count(), UINT32_MAX)));
  Send(a.session, e);
}

void Master::Dispatch(bool backups) {
  const auto now = Clock::now();
  for (const Assignment& a :
       backups ? scheduler_.DispatchWithBackups(now) : scheduler_.Dispatch(now))
    SendWork(a);
}

void Master::Housekeeping() {
  const auto now = Clock::now();
  if (!EnsureBatch().ok()) return;
  // Silent peers are gone; their items go back.
  std::vector<std::string> silent;
  for (auto& [id, peer] : peers_)
    if (now - peer.last_heard > net::kLiveness) silent.push_back(id);
  for (const std::string& id : silent)
    DropPeer(id, "silent for " + std::to_string(net::kLiveness.count()) + " ms");
  // Expired leases: their items go back to the queue (or fail), their credit comes back.
  std::vector<ExpiredLease> expired;
  const std::vector<ItemChange> changes = scheduler_.Expire(now, &expired);
  for (const ExpiredLease& lease : expired) {
    if (options_.metrics) options_.metrics->AddLeaseExpired();
    auto p = peers_.find(lease.session);
    spdlog::warn("lease of run {} gen {} #{} by {} expired", lease.key.run, lease.key.generation,
                 lease.key.index, p != peers_.end() ? p->second.name : "?");
  }
  Reissued(changes);
  // Queued items, then backup copies for idle workers.
  Dispatch(true);
  // Heartbeats to peers we have not sent anything to for an interval.
  for (auto& [id, peer] : peers_) {
    if (now - peer.last_sent >= net::kHeartbeatInterval) {
      wire::Envelope hb;
      hb.mutable_heartbeat();
      Send(id, hb);
    }
  }
  // Worker rates, and their rows for status readers.
  const double window = duration<double>(now - last_rate_).count();
  if (window >= 1.0) {
    for (auto& [id, peer] : peers_) {
      const double rate = peer.window_evaluations / window;
      peer.rate = peer.rate == 0 ? rate : kEwmaWeight * rate + (1 - kEwmaWeight) * peer.rate;
      peer.window_evaluations = 0;
    }
    last_rate_ = now;
  }
  if (now - last_touch_ >= kWorkerTouchInterval) {
    for (auto& [id, peer] : peers_)
      if (scheduler_.proven(id)) Write(TouchWorker(peer, true));
    last_touch_ = now;
  }
  PublishGauges();
}

metrics::RunGauges Master::RunGaugesOf(const LiveRun& run) {
  return {run.record.id, run.record.name, store::StateName(run.record.state), run.generation,
          run.record.best_fitness};
}

void Master::Rejected(const char* reason) {
  if (options_.metrics) options_.metrics->AddRejected(reason);
}

void Master::PublishGauges() {
  if (!options_.metrics) return;
  metrics::Gauges g;
  g.leases_in_flight = scheduler_.leases_in_flight();
  g.workers_connected = peers_.size();
  g.runs = ended_gauges_;
  g.queue_depth = scheduler_.queue_depth();
  for (const auto& [id, run] : runs_) g.runs.push_back(RunGaugesOf(run));
  options_.metrics->SetGauges(std::move(g));
  if (zap_) {
    const uint64_t refused = zap_->refused();
    options_.metrics->AddConnectionsRefused(refused - refused_reported_);
    refused_reported_ = refused;
  }
}

Status Master::Run() {
  last_tick_ = last_touch_ = last_rate_ = Clock::now();
  Dispatch();
  while (!stop_requested_.load() && !fatal_) {
    if (options_.exit_when_done && AllDone()) break;
    // Sleep until a message, the batch's commit time, or the next tick.
    const auto now = Clock::now();
    auto wait = kTick - (now - last_tick_);
    if (store_->in_transaction())
      wait = std::min<Clock::duration>(wait, kCommitInterval - (now - batch_opened_));
    const auto timeout = std::max<milliseconds>(milliseconds(0), duration_cast<milliseconds>(wait));
    zmq::pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items, 1, timeout);
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) spdlog::warn("poll: {}", e.what());
      continue;
    }
    if (items[0].revents & ZMQ_POLLIN) {
      Receive();
      Dispatch();
    }
    const auto t = Clock::now();
    if (t - last_tick_ >= kTick) {
      Housekeeping();
      if (options_.on_tick) options_.on_tick();
      last_tick_ = t;
    }
    if (store_->in_transaction() &&
        (t - batch_opened_ >= kCommitInterval || batch_results_ >= kCommitMaxResults)) {
      if (Status s = CommitBatch(); !s.ok()) break;
    }
  }
  if (fatal_) return *fatal_;
  if (Status s = EnsureBatch(); !s.ok()) return s;
  for (auto& [id, peer] : peers_)
    if (scheduler_.proven(id)) Write(TouchWorker(peer, false));
  Write(
      store_->AddEvent(std::nullopt, "master_stop", stop_requested_ ? "signal" : "all runs done"));
  return CommitBatch();
}

bool Master::AllDone() const {
  for (const auto& [id, run] : runs_)
    if (run.live()) return false;
  return true;
}

std::string Master::Summary() {
  std::string out;
  for (int64_t id : served_) {
    auto run = store_->FindRun(std::to_string(id));
    if (!run.ok()) continue;
    auto best = store_->Best(id);
    char line[256];
    if (!best.ok() || !best->has_value()) {
      std::snprintf(line, sizeof line, "run %lld '%s': %s, no completed generation\n",
                    static_cast<long long>(id), run->name.c_str(), store::StateName(run->state));
      out += line;
      continue;
    }
    const store::BestRecord& b = **best;
    std::snprintf(line, sizeof line,
                  "run %lld '%s': %s%s%s; best fitness %.17g (generation %llu, index %u)\n",
                  static_cast<long long>(id), run->name.c_str(), store::StateName(run->state),
                  run->stop_reason.empty() ? "" : " by ", run->stop_reason.c_str(), b.fitness,
                  static_cast<unsigned long long>(b.generation), b.index);
    out += line;
    out += "  genome:";
    for (double g : b.genome) {
      char num[32];
      std::snprintf(num, sizeof num, " %.17g", g);
      out += num;
    }
    out += "\n";
  }
  return out;
}

Json Master::StatusJson() {
  std::vector<RunStatus> runs;
  auto records = store_->Runs();
  if (records.ok()) {
    for (const store::RunRecord& r : *records) {
      auto live = runs_.find(r.id);
      const store::RunRecord& rec = live != runs_.end() ? live->second.record : r;
      RunStatus s = RunStatusFromRecord(rec);
      runs.push_back(std::move(s));
    }
  }
  std::vector<WorkerStatus> workers;
  const auto now = Clock::now();
  for (const auto& [id, p] : peers_) {
    WorkerStatus w;
    w.name = p.name;
    w.host = p.host;
    w.build_id = p.build_id;
    w.in_flight = static_cast<uint32_t>(scheduler_.held(id));
    w.evaluations = p.evaluations;
    w.evals_per_second = p.rate;
    w.last_contact_seconds = duration<double>(now - p.last_heard).count();
    workers.push_back(std::move(w));
  }
  return StatusDocument(runs, workers, "master");
}

}  // namespace simloid::master
