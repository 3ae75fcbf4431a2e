// Real evo-master, evo-worker and evo-ctl processes over 127.0.0.1. The promise under test:
// however the work is spread, interrupted or restarted, a run ends with the same best genome
// and fitness, bit for bit, as an undisturbed run with the same seed, and every individual of
// every generation is evaluated and counted exactly once.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "common/json_io.h"
#include "master/store/store.h"
#include "proto/protocol.pb.h"
#include "tests/integration/process.h"

namespace simloid::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = SIMLOID_BIN_DIR;
const std::string kMaster = kBin + "/evo-master";
const std::string kWorker = kBin + "/evo-worker";
const std::string kCtl = kBin + "/evo-ctl";

// Rastrigin over a symmetric sine N1 genome (31 genes): no physics, instant episodes.
constexpr uint32_t kPopulation = 12, kSelection = 4, kGenerations = 8;
constexpr uint64_t kExpectedEvaluations =
    kPopulation + uint64_t{kGenerations - 1} * (kPopulation - kSelection);
const char* const kSetup = R"(name: "rastrigin-it"
seed: 20061
controller { type: "sine" sine { harmonics: 1 symmetric: true } }
task { type: "rastrigin" }
evolution {
  population: 12 selection: 4 max_generations: 8 padding: CROSSOVER
  individual_mutation_probability: 0.8 gene_mutation_probability: 0.3 gene_mutation_sigma: 0.3
  init { type: GAUSSIAN mean: 0 sigma: 1.0 }
}
)";

fs::path TestDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("simloid_it_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string WriteSetup(const fs::path& dir, const std::string& text) {
  const std::string path = (dir / "setup.pbtxt").string();
  std::ofstream(path) << text;
  return path;
}

struct Outcome {
  std::string best_json;  // evo-ctl best --json: fitness and genome with 17 digits
  std::string history;    // evo-ctl history --csv
};

Outcome Collect(const fs::path& dir, const std::string& db) {
  Outcome o;
  auto best =
      RunCommand({kCtl, "--db", db, "best", "rastrigin-it", "--json"}, (dir / "ctl_best").string());
  EXPECT_EQ(best.code, 0) << best.err;
  o.best_json = best.out;
  auto history = RunCommand({kCtl, "--db", db, "history", "rastrigin-it", "--csv"},
                            (dir / "ctl_history").string());
  EXPECT_EQ(history.code, 0) << history.err;
  o.history = history.out;
  return o;
}

// Every generation complete, every individual done exactly once, the counters agree.
void ExpectCompleteAndCountedOnce(const std::string& db) {
  auto store = store::Store::Open(db, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok()) << store.error().message;
  auto run = (*store)->FindRun("rastrigin-it");
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->state, store::RunState::kFinished);
  EXPECT_EQ(run->stop_reason, "max_generations");
  EXPECT_EQ(run->generation, kGenerations - 1);
  EXPECT_EQ(run->evaluations, kExpectedEvaluations);
  auto generations = (*store)->Generations(run->id);
  ASSERT_TRUE(generations.ok());
  ASSERT_EQ(generations->size(), kGenerations);
  uint64_t evaluated = 0;
  for (const auto& g : *generations) {
    EXPECT_EQ(g.state, store::GenerationState::kDone) << "generation " << g.generation;
    auto inds = (*store)->Individuals(run->id, g.generation);
    ASSERT_TRUE(inds.ok());
    ASSERT_EQ(inds->size(), kPopulation) << "generation " << g.generation;
    uint64_t here = 0;
    for (const auto& i : *inds) {
      EXPECT_EQ(i.status, store::ItemStatus::kDone) << "gen " << g.generation << " #" << i.index;
      EXPECT_TRUE(i.fitness.has_value());
      if (i.origin == "survivor") {
        EXPECT_TRUE(i.worker.empty());
      } else {
        ++here;
        EXPECT_FALSE(i.worker.empty()) << "gen " << g.generation << " #" << i.index;
        EXPECT_GE(i.attempts, 1u);
      }
    }
    EXPECT_EQ(here, g.evaluations) << "generation " << g.generation;
    evaluated += here;
  }
  EXPECT_EQ(evaluated, kExpectedEvaluations);
}

// The undisturbed run, once per test binary: one local worker.
const Outcome& Reference() {
  static const Outcome outcome = [] {
    fs::path dir = TestDir("reference");
    const std::string db = (dir / "ref.db").string();
    auto r = RunCommand({kMaster, "--db", db, "--setup", WriteSetup(dir, kSetup), "--bind",
                         "tcp://127.0.0.1:0", "--local-workers", "1", "--exit-when-done"},
                        (dir / "master").string(), 60s);
    EXPECT_EQ(r.code, 0) << r.err;
    ExpectCompleteAndCountedOnce(db);
    return Collect(dir, db);
  }();
  return outcome;
}

void ExpectSameAsReference(const fs::path& dir, const std::string& db) {
  ExpectCompleteAndCountedOnce(db);
  const Outcome o = Collect(dir, db);
  const Outcome& ref = Reference();
  ASSERT_FALSE(ref.best_json.empty());
  EXPECT_EQ(o.best_json, ref.best_json);
  EXPECT_EQ(o.history, ref.history);
}

// A worker spoken by hand over a DEALER socket: the test decides every message, for peers
// that misbehave or whose episodes fail, which a real evo-worker would not do on cue.
class HandWorker {
 public:
  HandWorker(zmq::context_t& ctx, const std::string& endpoint)
      : socket_(ctx, zmq::socket_type::dealer) {
    socket_.set(zmq::sockopt::linger, 1000);
    socket_.connect(endpoint);
  }
  void Hello(const std::string& name, const std::string& build, uint32_t credit = 1) {
    wire::Envelope hello;
    hello.set_version(1);
    hello.mutable_hello()->set_name(name);
    hello.mutable_hello()->set_build_id(build);
    hello.mutable_hello()->set_credit(credit);
    Send(hello);
  }
  void Send(const wire::Envelope& e) {
    socket_.send(zmq::buffer(e.SerializeAsString()), zmq::send_flags::none);
  }
  // The next message of type `want` within 5 s. Messages of other types that arrive first are
  // kept for later calls (an Ack waits for the commit, so the next Work may come before it).
  wire::Envelope Next(wire::Envelope::BodyCase want) {
    for (auto it = backlog_.begin(); it != backlog_.end(); ++it) {
      if (it->body_case() != want) continue;
      wire::Envelope e = *it;
      backlog_.erase(it);
      return e;
    }
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline) {
      zmq::pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
      zmq::poll(items, 1, 100ms);
      zmq::message_t m;
      if (!(items[0].revents & ZMQ_POLLIN) || !socket_.recv(m, zmq::recv_flags::none)) continue;
      wire::Envelope e;
      if (!e.ParseFromArray(m.data(), static_cast<int>(m.size()))) continue;
      if (e.body_case() == want) return e;
      if (e.body_case() != wire::Envelope::kHeartbeat) backlog_.push_back(e);
    }
    ADD_FAILURE() << "no message of type " << want;
    return wire::Envelope();
  }
  static wire::Envelope ResultFor(const wire::ItemKey& key, double fitness, double wall = 0.01) {
    wire::Envelope e;
    e.set_version(1);
    *e.mutable_result()->mutable_key() = key;
    e.mutable_result()->set_fitness(fitness);
    e.mutable_result()->set_wall_seconds(wall);
    e.mutable_result()->set_credit(1);
    return e;
  }
  static wire::Envelope ErrorFor(const wire::Work& work, const std::string& error) {
    wire::Envelope e;
    e.set_version(1);
    *e.mutable_result()->mutable_key() = work.key();
    e.mutable_result()->set_attempt(work.attempt());
    e.mutable_result()->set_error(error);
    e.mutable_result()->set_credit(1);
    return e;
  }

 private:
  zmq::socket_t socket_;
  std::vector<wire::Envelope> backlog_;
};

class EvolutionIT : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TestDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    db_ = (dir_ / "evo.db").string();
    endpoint_file_ = (dir_ / "endpoint").string();
  }

  std::unique_ptr<Process> StartMaster(const std::string& bind, bool with_setup,
                                       const char* setup = kSetup) {
    std::vector<std::string> argv = {
        kMaster,           "--db", db_, "--bind", bind, "--endpoint-file", endpoint_file_,
        "--exit-when-done"};
    if (with_setup) {
      argv.push_back("--setup");
      argv.push_back(WriteSetup(dir_, setup));
    }
    fs::remove(endpoint_file_);
    auto p =
        std::make_unique<Process>(argv, (dir_ / ("master" + std::to_string(++masters_))).string());
    endpoint_ = WaitForEndpoint(endpoint_file_, *p);
    EXPECT_FALSE(endpoint_.empty()) << "master did not start: " << p->Stderr();
    return p;
  }

  std::unique_ptr<Process> StartWorker(const std::string& name, int delay_ms = 0) {
    std::vector<std::string> argv = {kWorker, "--master", endpoint_, "--jobs", "1", "--name", name};
    if (delay_ms) {
      argv.push_back("--test-episode-delay-ms");
      argv.push_back(std::to_string(delay_ms));
    }
    return std::make_unique<Process>(argv, (dir_ / name).string());
  }

  // Runs SQL on the stopped master's database with the sqlite3 shell, as an older build would
  // have left it; the shell's output is the SELECTs' rows.
  Output RewriteDatabase(const std::string& sql) {
    return RunCommand({"/usr/bin/sqlite3", db_, sql}, (dir_ / "sqlite").string());
  }

  // Evaluations durable so far (read-only, beside the running master).
  uint64_t Evaluations() {
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    if (!store.ok()) return 0;
    auto run = (*store)->FindRun("rastrigin-it");
    return run.ok() ? run->evaluations : 0;
  }
  // How many runs the file holds; -1 when it cannot be read.
  int RunsInDatabase() {
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    if (!store.ok()) return -1;
    auto runs = (*store)->Runs();
    return runs.ok() ? static_cast<int>(runs->size()) : -1;
  }
  void WaitForEvaluations(uint64_t n, std::chrono::milliseconds timeout = 30s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (Evaluations() < n && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(20ms);
  }

  fs::path dir_;
  std::string db_, endpoint_file_, endpoint_;
  int masters_ = 0;
};

TEST_F(EvolutionIT, MasterAndThreeWorkersFinishARun) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  std::vector<std::unique_ptr<Process>> workers;
  for (int i = 1; i <= 3; ++i) workers.push_back(StartWorker("w" + std::to_string(i)));
  auto code = master->Wait(60s);
  ASSERT_TRUE(code.has_value()) << "master did not finish";
  EXPECT_EQ(*code, 0) << master->Stderr();
  EXPECT_NE(master->Stdout().find("best fitness"), std::string::npos);
  ExpectSameAsReference(dir_, db_);
  // Workers outlive their master (they wait for it to come back) and detach cleanly.
  for (auto& w : workers) {
    EXPECT_TRUE(w->Running());
    w->Signal(SIGTERM);
    EXPECT_EQ(w->Wait(10s), std::optional<int>(0)) << w->Stderr();
  }
}

TEST_F(EvolutionIT, WorkerKilledMidEpisodeLosesNothing) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  auto a = StartWorker("a", 100), b = StartWorker("b", 100), c = StartWorker("c", 100);
  WaitForEvaluations(10);
  // Every 100 ms episode: the kill lands mid-episode.
  b->Signal(SIGKILL);
  ASSERT_TRUE(b->Wait(5s).has_value());
  auto code = master->Wait(60s);
  ASSERT_TRUE(code.has_value()) << "master did not finish";
  EXPECT_EQ(*code, 0) << master->Stderr();
  ExpectSameAsReference(dir_, db_);
}

TEST_F(EvolutionIT, MasterKilledMidGenerationResumesFromItsFile) {
  const std::string bind = "tcp://127.0.0.1:" + std::to_string(FreePort());
  auto master = StartMaster(bind, true);
  std::vector<std::unique_ptr<Process>> workers;
  for (const char* n : {"a", "b", "c"}) workers.push_back(StartWorker(n, 40));
  WaitForEvaluations(kExpectedEvaluations / 3);
  master->Signal(SIGKILL);
  ASSERT_TRUE(master->Wait(5s).has_value());
  {
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    ASSERT_TRUE(store.ok()) << store.error().message;
    auto run = (*store)->FindRun("rastrigin-it");
    ASSERT_TRUE(run.ok());
    EXPECT_EQ(run->state, store::RunState::kRunning);  // killed before the end
    EXPECT_LT(run->evaluations, kExpectedEvaluations);
  }
  // The same port: the workers that never stopped find the new master themselves.
  auto again = StartMaster(bind, false);
  auto code = again->Wait(60s);
  ASSERT_TRUE(code.has_value()) << "restarted master did not finish";
  EXPECT_EQ(*code, 0) << again->Stderr();
  EXPECT_NE(again->Stderr().find("resuming"), std::string::npos);
  ExpectSameAsReference(dir_, db_);
}

// `evo-master --db D --setup S` run again after a crash (a systemd restart, a resubmitted job)
// resumes S's run instead of adding a second copy beside it that competes for the workers; a
// changed setup under the same name is refused and leaves the file as it was; once the run has
// finished, the same command leaves it alone.
TEST_F(EvolutionIT, SameCommandAfterACrashResumesTheRunInsteadOfAddingOne) {
  const std::string bind = "tcp://127.0.0.1:" + std::to_string(FreePort());
  auto master = StartMaster(bind, true);
  std::vector<std::unique_ptr<Process>> workers;
  for (const char* n : {"a", "b"}) workers.push_back(StartWorker(n, 40));
  WaitForEvaluations(kExpectedEvaluations / 3);
  master->Signal(SIGKILL);
  ASSERT_TRUE(master->Wait(5s).has_value());
  const uint64_t before = Evaluations();

  std::string changed = kSetup;
  changed.replace(changed.find("seed: 20061"), 11, "seed: 20062");
  Process refused({kMaster, "--db", db_, "--bind", bind, "--setup", WriteSetup(dir_, changed),
                   "--exit-when-done"},
                  (dir_ / "refused").string());
  EXPECT_EQ(refused.Wait(30s), std::optional<int>(2)) << refused.Stderr();
  EXPECT_NE(refused.Stderr().find("run 1 'rastrigin-it'"), std::string::npos) << refused.Stderr();
  EXPECT_NE(refused.Stderr().find("setup differs"), std::string::npos) << refused.Stderr();
  EXPECT_NE(refused.Stderr().find("--set name=NEW"), std::string::npos) << refused.Stderr();
  EXPECT_EQ(RunsInDatabase(), 1);
  EXPECT_EQ(Evaluations(), before);
  // What a build from before controller.sine.start_phase stored: the text without the field,
  // and that text's hash. The same setup read by this build is still the same setup.
  auto older = RewriteDatabase(
      "UPDATE runs SET setup_text = replace(setup_text, char(10) || '    start_phase: 0', ''), "
      "setup_hash = '0123456789abcdef0123456789abcdef'; SELECT setup_text FROM runs;");
  ASSERT_EQ(older.code, 0) << older.err;
  ASSERT_EQ(older.out.find("start_phase"), std::string::npos) << older.out;
  ASSERT_NE(older.out.find("ramp_seconds: 0"), std::string::npos) << older.out;

  // The same command as at the start, to its end: one run in the file, the undisturbed bits.
  auto same_command_says = [&](const std::string& said) {
    auto again = StartMaster(bind, true);
    auto code = again->Wait(60s);
    ASSERT_TRUE(code.has_value()) << "the master did not exit";
    EXPECT_EQ(*code, 0) << again->Stderr();
    EXPECT_NE(again->Stderr().find(said), std::string::npos) << again->Stderr();
    EXPECT_EQ(RunsInDatabase(), 1);
    ExpectSameAsReference(dir_, db_);
  };
  same_command_says("resuming it, not adding another");
  // Once finished, it leaves the run alone instead of evolving its bits a second time under its
  // name (evo-ctl would then answer for the copy).
  same_command_says("finished already");
}

// A run added before setups carried their files (schema < 5) names the robot by path. It still
// resumes: the master reads the file once, names it by hash from then on, and the run ends with
// the bits of an undisturbed run (the seeds do not depend on the setup's hash).
TEST_F(EvolutionIT, RunNamingFilesByPathResumesAndNamesThemByHash) {
  const std::string bind = "tcp://127.0.0.1:" + std::to_string(FreePort());
  auto master = StartMaster(bind, true);
  auto worker = StartWorker("a", 40);
  WaitForEvaluations(kExpectedEvaluations / 3);
  master->Signal(SIGKILL);
  ASSERT_TRUE(master->Wait(5s).has_value());
  worker->Signal(SIGKILL);
  worker->Wait(5s);
  // What an older master stored: the path as the setup file gave it.
  auto old_setup = RewriteDatabase(
      "UPDATE runs SET setup_text = replace(setup_text, substr(setup_text, "
      "instr(setup_text, 'sha256:'), 71), 'bioloid.urdf'); DELETE FROM files; "
      "SELECT setup_text FROM runs;");
  ASSERT_EQ(old_setup.code, 0) << old_setup.err;
  ASSERT_NE(old_setup.out.find("model: \"bioloid.urdf\""), std::string::npos) << old_setup.out;

  auto again = StartMaster(bind, false);
  auto fresh_worker = StartWorker("b");
  auto code = again->Wait(60s);
  ASSERT_TRUE(code.has_value()) << "restarted master did not finish";
  EXPECT_EQ(*code, 0) << again->Stderr();
  EXPECT_NE(again->Stderr().find("named 1 file(s) by path"), std::string::npos) << again->Stderr();
  ExpectSameAsReference(dir_, db_);
  auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok());
  auto run = (*store)->FindRun("rastrigin-it");
  ASSERT_TRUE(run.ok());
  EXPECT_NE(run->setup_text.find("model: \"sha256:"), std::string::npos) << run->setup_text;
}

// CMA-ES through the same seam: its state (mean, sigma, C, paths, restarts) is stored with every
// generation, so a master killed mid-generation resumes with the bits of an undisturbed run.
// IPOP with a loose tolx restarts three times within the run (lambda 8 -> 64, 760 evaluations),
// so the kill lands after restarts and the restart path is resumed too.
const char* const kCmaSetup = R"(name: "cma-it"
seed: 20062
controller { type: "sine" sine { harmonics: 1 symmetric: true } }
task { type: "rastrigin" }
evolution {
  algorithm: CMA_ES
  max_generations: 14
  init { type: GAUSSIAN mean: 0 }
  cma_es { lambda: 8 sigma0: 0.2 restarts: IPOP tolx: 0.22 }
}
)";

struct CmaOutcome {
  std::string best, history, status, mean, mean_of_0, best_of_3;
};

CmaOutcome CollectCma(const fs::path& dir, const std::string& db) {
  CmaOutcome o;
  auto best =
      RunCommand({kCtl, "--db", db, "best", "cma-it", "--json"}, (dir / "cma_best").string());
  EXPECT_EQ(best.code, 0) << best.err;
  // One fixed world per genome: its best is a fair figure, so no luckiest-draw note.
  EXPECT_NE(best.out.find("\"noisy_fitness\": false"), std::string::npos) << best.out;
  EXPECT_EQ(best.err.find("luckiest draw"), std::string::npos) << best.err;
  o.best = best.out;
  auto history =
      RunCommand({kCtl, "--db", db, "history", "cma-it", "--csv"}, (dir / "cma_history").string());
  EXPECT_EQ(history.code, 0) << history.err;
  o.history = history.out;
  auto status = RunCommand({kCtl, "--db", db, "status", "--json"}, (dir / "cma_status").string());
  EXPECT_EQ(status.code, 0) << status.err;
  o.status = status.out;
  auto ctl_best = [&](std::vector<std::string> more, const char* log) {
    std::vector<std::string> args = {kCtl, "--db", db, "best", "cma-it", "--json"};
    args.insert(args.end(), more.begin(), more.end());
    auto r = RunCommand(args, (dir / log).string());
    EXPECT_EQ(r.code, 0) << r.err;
    return r.out;
  };
  o.mean = ctl_best({"--mean"}, "cma_mean");
  o.mean_of_0 = ctl_best({"--mean", "--generation", "0"}, "cma_mean0");
  o.best_of_3 = ctl_best({"--generation", "3"}, "cma_best3");
  return o;
}

TEST_F(EvolutionIT, CmaEsMasterKilledMidGenerationResumesBitForBit) {
  fs::path ref_dir = dir_ / "reference";
  fs::create_directories(ref_dir);
  const std::string ref_db = (ref_dir / "ref.db").string();
  auto r = RunCommand({kMaster, "--db", ref_db, "--setup", WriteSetup(ref_dir, kCmaSetup), "--bind",
                       "tcp://127.0.0.1:0", "--local-workers", "1", "--exit-when-done"},
                      (ref_dir / "master").string(), 60s);
  ASSERT_EQ(r.code, 0) << r.err;
  const CmaOutcome ref = CollectCma(ref_dir, ref_db);
  auto doc = ParseJson(ref.status);
  ASSERT_TRUE(doc.ok()) << ref.status;
  const Json& run = doc->at("runs").at(0);
  EXPECT_EQ(run.at("algorithm").get<std::string>(), "CMA_ES");
  EXPECT_TRUE(run.at("sigma").is_number());
  EXPECT_GE(run.at("restarts").get<double>(), 1) << "the setup should cross an IPOP restart";
  EXPECT_NE(ref.history.find("generation,best,mean,min,sigma"), std::string::npos);
  // "best so far" is the best of every generation, which is what `best` replays; after the
  // restarts the last generation's best is below it, so the two fields must differ here.
  auto best_doc = ParseJson(ref.best);
  ASSERT_TRUE(best_doc.ok()) << ref.best;
  EXPECT_EQ(run.at("best_so_far").get<double>(), best_doc->at("fitness").get<double>());
  EXPECT_LT(run.at("best_fitness").get<double>(), run.at("best_so_far").get<double>());
  // best --mean: generation 0 was sampled around the init block's genome (all 0 here), the
  // newest generation around a mean it moved to; neither carries a fitness, as neither was played.
  auto mean0 = ParseJson(ref.mean_of_0);
  auto mean = ParseJson(ref.mean);
  ASSERT_TRUE(mean0.ok() && mean.ok()) << ref.mean_of_0 << ref.mean;
  EXPECT_EQ(mean0->at("kind").get<std::string>(), "cma_mean");
  EXPECT_FALSE(mean0->contains("fitness"));
  for (const Json& g : mean0->at("genome")) EXPECT_EQ(g.get<double>(), 0.0) << ref.mean_of_0;
  EXPECT_EQ(mean->at("generation").get<uint64_t>(), run.at("generation").get<uint64_t>());
  EXPECT_NE(mean->at("genome"), mean0->at("genome"));
  EXPECT_EQ(mean->at("sigma").get<double>(), run.at("sigma").get<double>());
  // best --generation 3: that generation's best, which the history's row 3 names.
  auto best3 = ParseJson(ref.best_of_3);
  ASSERT_TRUE(best3.ok()) << ref.best_of_3;
  EXPECT_EQ(best3->at("generation").get<uint64_t>(), 3u);

  const std::string bind = "tcp://127.0.0.1:" + std::to_string(FreePort());
  auto master = StartMaster(bind, true, kCmaSetup);
  std::vector<std::unique_ptr<Process>> workers;
  for (const char* n : {"a", "b", "c"}) workers.push_back(StartWorker(n, 40));
  auto evaluations = [&] {
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    if (!store.ok()) return uint64_t{0};
    auto found = (*store)->FindRun("cma-it");
    return found.ok() ? found->evaluations : 0;
  };
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (evaluations() < 300 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  master->Signal(SIGKILL);
  ASSERT_TRUE(master->Wait(5s).has_value());
  {
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    ASSERT_TRUE(store.ok()) << store.error().message;
    auto found = (*store)->FindRun("cma-it");
    ASSERT_TRUE(found.ok());
    EXPECT_EQ(found->state, store::RunState::kRunning);  // killed before the end
  }
  auto again = StartMaster(bind, false);
  auto code = again->Wait(60s);
  ASSERT_TRUE(code.has_value()) << "restarted master did not finish";
  EXPECT_EQ(*code, 0) << again->Stderr();
  EXPECT_NE(again->Stderr().find("resuming"), std::string::npos);
  const CmaOutcome o = CollectCma(dir_, db_);
  EXPECT_EQ(o.best, ref.best);
  EXPECT_EQ(o.history, ref.history);
  EXPECT_EQ(o.mean, ref.mean);
  EXPECT_EQ(o.mean_of_0, ref.mean_of_0);
  EXPECT_EQ(o.best_of_3, ref.best_of_3);
}

TEST_F(EvolutionIT, WorkersAttachAndDetachDuringARun) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  auto first = StartWorker("first", 30);
  WaitForEvaluations(6);
  auto second = StartWorker("second", 30), third = StartWorker("third", 30);
  WaitForEvaluations(25);
  // Detach: finishes its episode, says goodbye, exits 0.
  first->Signal(SIGTERM);
  EXPECT_EQ(first->Wait(10s), std::optional<int>(0)) << first->Stderr();
  auto status =
      RunCommand({kCtl, "--master", endpoint_, "status", "--json"}, (dir_ / "ctl_status").string());
  EXPECT_EQ(status.code, 0) << status.err;
  EXPECT_NE(status.out.find("\"workers\""), std::string::npos);
  EXPECT_NE(status.out.find("\"second\""), std::string::npos);
  EXPECT_EQ(status.out.find("\"first\""), std::string::npos) << status.out;
  auto fourth = StartWorker("fourth", 30);
  auto code = master->Wait(60s);
  ASSERT_TRUE(code.has_value()) << "master did not finish";
  EXPECT_EQ(*code, 0) << master->Stderr();
  ExpectSameAsReference(dir_, db_);
}

// A worker that hangs on its item must not stall the generation: when the queue is empty,
// idle workers get backup copies of the oldest leases.
TEST_F(EvolutionIT, HungWorkerDoesNotStallAGeneration) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  auto hung = StartWorker("hung", 600000);  // each "episode" takes 10 minutes
  std::this_thread::sleep_for(300ms);       // it takes the first item
  auto fast = StartWorker("fast");
  const auto t0 = std::chrono::steady_clock::now();
  auto code = master->Wait(30s);
  ASSERT_TRUE(code.has_value()) << "a hung worker stalled the run";
  EXPECT_EQ(*code, 0) << master->Stderr();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 15s);
  ExpectSameAsReference(dir_, db_);
}

// --jobs N: one supervisor, N episode processes; SIGTERM detaches them all with exit 0.
TEST_F(EvolutionIT, JobsRunsEpisodeProcessesUnderOneSupervisor) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  Process worker({kWorker, "--master", endpoint_, "--jobs", "3", "--name", "multi"},
                 (dir_ / "multi").string());
  auto code = master->Wait(60s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << master->Stderr();
  ExpectSameAsReference(dir_, db_);
  // Each process attached under its own name. (Not the workers table: a worker gets its row
  // only once it delivered a counted result, and on a loaded machine the other two may finish
  // the short run before the third does.)
  const std::string log = master->Stderr();
  for (const char* name : {"multi/1", "multi/2", "multi/3"})
    EXPECT_NE(log.find(std::string("worker ") + name + " attached"), std::string::npos)
        << name << " never attached:\n"
        << log;
  worker.Signal(SIGTERM);
  EXPECT_EQ(worker.Wait(10s), std::optional<int>(0)) << worker.Stderr();
}

TEST_F(EvolutionIT, PauseResumeStopFromCtl) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  auto worker = StartWorker("w", 30);
  WaitForEvaluations(14);  // generation 0 (12) is complete, so there is a best to read
  auto pause = RunCommand({kCtl, "--db", db_, "pause", "rastrigin-it"}, (dir_ / "pause").string());
  ASSERT_EQ(pause.code, 0) << pause.err;
  EXPECT_EQ(pause.out, "run 1 'rastrigin-it': paused\n");
  std::this_thread::sleep_for(300ms);  // in-flight items drain
  const uint64_t paused_at = Evaluations();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(Evaluations(), paused_at);
  // best and history read the same from the running master's socket as from its file.
  for (const char* command : {"best", "history"}) {
    auto from_master = RunCommand({kCtl, "--master", endpoint_, command, "rastrigin-it", "--json"},
                                  (dir_ / (std::string(command) + "_master")).string());
    auto from_db = RunCommand({kCtl, "--db", db_, command, "rastrigin-it", "--json"},
                              (dir_ / (std::string(command) + "_db")).string());
    EXPECT_EQ(from_master.code, 0) << from_master.err;
    EXPECT_EQ(from_db.code, 0) << from_db.err;
    EXPECT_EQ(from_master.out, from_db.out);
  }
  auto unknown =
      RunCommand({kCtl, "--master", endpoint_, "best", "no-such-run"}, (dir_ / "unknown").string());
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("no-such-run"), std::string::npos) << unknown.err;
  // --mean and --generation travel to the master; a GA run has no mean, a generation not yet
  // complete no best, and each says so by name.
  auto no_mean = RunCommand({kCtl, "--master", endpoint_, "best", "rastrigin-it", "--mean"},
                            (dir_ / "no_mean").string());
  EXPECT_EQ(no_mean.code, 2);
  EXPECT_NE(no_mean.err.find("runs the GA, which keeps no distribution mean"), std::string::npos)
      << no_mean.err;
  auto not_yet =
      RunCommand({kCtl, "--master", endpoint_, "best", "rastrigin-it", "--generation", "999"},
                 (dir_ / "not_yet").string());
  EXPECT_EQ(not_yet.code, 2);
  EXPECT_NE(not_yet.err.find("no completed generation 999"), std::string::npos) << not_yet.err;
  auto of_0 = RunCommand(
      {kCtl, "--master", endpoint_, "best", "rastrigin-it", "--generation", "0", "--json"},
      (dir_ / "of_0_master").string());
  auto of_0_db =
      RunCommand({kCtl, "--db", db_, "best", "rastrigin-it", "--generation", "0", "--json"},
                 (dir_ / "of_0_db").string());
  EXPECT_EQ(of_0.code, 0) << of_0.err;
  EXPECT_EQ(of_0.out, of_0_db.out);
  auto status = RunCommand({kCtl, "--db", db_, "status", "--json"}, (dir_ / "status").string());
  EXPECT_NE(status.out.find("\"paused\""), std::string::npos) << status.out;
  auto resume =
      RunCommand({kCtl, "--master", endpoint_, "resume", "1"}, (dir_ / "resume").string());
  ASSERT_EQ(resume.code, 0) << resume.err;
  WaitForEvaluations(paused_at + 5);
  EXPECT_GT(Evaluations(), paused_at);
  auto stop = RunCommand({kCtl, "--db", db_, "stop", "rastrigin-it"}, (dir_ / "stop").string());
  ASSERT_EQ(stop.code, 0) << stop.err;
  EXPECT_EQ(master->Wait(20s), std::optional<int>(0)) << master->Stderr();
  auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok());
  EXPECT_EQ((*store)->FindRun("rastrigin-it")->state, store::RunState::kStopped);
  auto bad = RunCommand({kCtl, "--db", db_, "best", "no-such-run"}, (dir_ / "bad").string());
  EXPECT_EQ(bad.code, 2);
}

// evo-ctl set (thesis §3.4.4: parameters "configurable while during a running evolution"): a
// refused change leaves the stored setup as it was; an accepted one is durable, logged as an
// event, and still holds after a kill -9 and restart: the lowered generation limit ends the run.
TEST_F(EvolutionIT, ParametersChangeDuringARunAndSurviveARestart) {
  const std::string bind = "tcp://127.0.0.1:" + std::to_string(FreePort());
  auto master = StartMaster(bind, true);
  // 100 ms episodes: the change lands in generation 0 (12 episodes), long before generation 2.
  auto worker = StartWorker("w", 100);
  WaitForEvaluations(1);
  auto setup_text = [&] {
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    return store.ok() ? (*store)->FindRun("rastrigin-it")->setup_text : std::string();
  };
  const std::string before = setup_text();
  ASSERT_FALSE(before.empty());
  auto refused = RunCommand({kCtl, "--db", db_, "set", "rastrigin-it", "task.type=sphere"},
                            (dir_ / "refused").string());
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("task.type cannot change during a run"), std::string::npos)
      << refused.err;
  auto invalid = RunCommand({kCtl, "--db", db_, "set", "rastrigin-it", "evolution.selection=13"},
                            (dir_ / "invalid").string());
  EXPECT_EQ(invalid.code, 2);
  EXPECT_NE(invalid.err.find("selection"), std::string::npos) << invalid.err;
  EXPECT_EQ(setup_text(), before);

  auto set = RunCommand({kCtl, "--master", endpoint_, "set", "rastrigin-it",
                         "evolution.max_generations=3", "evolution.gene_mutation_sigma=0.1"},
                        (dir_ / "set").string());
  ASSERT_EQ(set.code, 0) << set.err;
  // A change is confirmed, with the generation it holds from (never silent).
  EXPECT_NE(set.out.find("run 1 'rastrigin-it': from generation "), std::string::npos) << set.out;
  EXPECT_NE(set.out.find(": evolution.max_generations=3 evolution.gene_mutation_sigma=0.1\n"),
            std::string::npos)
      << set.out;
  EXPECT_NE(setup_text().find("max_generations: 3\n"), std::string::npos) << setup_text();
  EXPECT_NE(setup_text().find("gene_mutation_sigma: 0.1\n"), std::string::npos);

  master->Signal(SIGKILL);
  ASSERT_TRUE(master->Wait(5s).has_value());
  auto again = StartMaster(bind, false);
  auto code = again->Wait(60s);
  ASSERT_TRUE(code.has_value()) << "restarted master did not finish";
  EXPECT_EQ(*code, 0) << again->Stderr();
  EXPECT_NE(again->Stderr().find("resuming"), std::string::npos) << "killed after the run ended";
  auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok());
  auto run = (*store)->FindRun("rastrigin-it");
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->state, store::RunState::kFinished);
  EXPECT_EQ(run->stop_reason, "max_generations");
  EXPECT_EQ(run->generation, 2u);  // generations 0, 1, 2 instead of the setup's 8
  auto events = (*store)->Events(run->id);
  ASSERT_TRUE(events.ok());
  int changes = 0;
  for (const auto& e : *events) {
    if (e.kind != "parameter_change") continue;
    ++changes;
    EXPECT_NE(e.detail.find("evolution.max_generations=3 evolution.gene_mutation_sigma=0.1"),
              std::string::npos)
        << e.detail;
  }
  EXPECT_EQ(changes, 1);
}

// SIGTERM: the master commits and exits 0; started again with a second setup it resumes the
// first run and serves both (fair share), and the first ends as if never interrupted.
TEST_F(EvolutionIT, GracefulStopThenTwoRunsShareTheWorkers) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  auto worker = StartWorker("w", 20);
  WaitForEvaluations(15);
  master->Signal(SIGTERM);
  EXPECT_EQ(master->Wait(10s), std::optional<int>(0)) << master->Stderr();
  worker->Signal(SIGTERM);
  EXPECT_EQ(worker->Wait(10s), std::optional<int>(0)) << worker->Stderr();

  std::string second = kSetup;
  second.replace(second.find("rastrigin-it"), 12, "sphere-second");
  second.replace(second.find("\"rastrigin\""), 11, "\"sphere\"");
  auto r = RunCommand({kMaster, "--db", db_, "--setup", WriteSetup(dir_, second), "--bind",
                       "tcp://127.0.0.1:0", "--local-workers", "2", "--exit-when-done"},
                      (dir_ / "master_both").string(), 60s);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming"), std::string::npos);
  ExpectSameAsReference(dir_, db_);
  auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok());
  auto other = (*store)->FindRun("sphere-second");
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other->state, store::RunState::kFinished);
  EXPECT_EQ(other->evaluations, kExpectedEvaluations);
  // Fair share: the two runs progressed side by side, not one after the other.
  auto first_gens = (*store)->Generations((*store)->FindRun("rastrigin-it")->id);
  auto second_gens = (*store)->Generations(other->id);
  ASSERT_TRUE(first_gens.ok() && second_gens.ok());
  EXPECT_LT(second_gens->front().started_at, first_gens->back().started_at);

  // evo-ctl status RUN: that run alone, by name or by number; an unknown one is refused with the
  // names there are, so a script never takes another run's figures for its own.
  for (const std::string& which : {std::string("sphere-second"), std::to_string(other->id)}) {
    auto one =
        RunCommand({kCtl, "--db", db_, "status", which, "--json"}, (dir_ / "status_one").string());
    ASSERT_EQ(one.code, 0) << one.err;
    auto doc = ParseJson(one.out);
    ASSERT_TRUE(doc.ok()) << one.out;
    ASSERT_EQ((*doc)["runs"].size(), 1u) << one.out;
    EXPECT_EQ((*doc)["runs"][0]["name"], "sphere-second") << which;
  }
  auto text =
      RunCommand({kCtl, "--db", db_, "status", "sphere-second"}, (dir_ / "status_text").string());
  EXPECT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("sphere-second"), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find("rastrigin-it"), std::string::npos) << text.out;
  auto none = RunCommand({kCtl, "--db", db_, "status", "nosuch"}, (dir_ / "status_none").string());
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find(db_ + " holds no run 'nosuch' (runs: rastrigin-it, sphere-second)"),
            std::string::npos)
      << none.err;
  EXPECT_EQ(none.out, "");
}

// Incremental evolution (table A.2): a run started from another run's best (RUN_BEST) or from a
// genome file written by evo-ctl (GENOME_FILE), lifted from 1 to 2 harmonics with zeros for
// the new terms. Rastrigin scores a zero gene 0, so the lifted genome keeps its fitness.
TEST_F(EvolutionIT, IncrementalEvolutionStartsFromAnotherRunsBest) {
  auto r = RunCommand({kMaster, "--db", db_, "--setup", WriteSetup(dir_, kSetup), "--bind",
                       "tcp://127.0.0.1:0", "--local-workers", "1", "--exit-when-done"},
                      (dir_ / "master_first").string(), 60s);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string genome_file = (dir_ / "best.genome").string();
  auto out = RunCommand({kCtl, "--db", db_, "best", "rastrigin-it", "--out", genome_file},
                        (dir_ / "ctl_out").string());
  ASSERT_EQ(out.code, 0) << out.err;
  double first_best;
  {
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    first_best = (*(*store)->Best((*store)->FindRun("rastrigin-it")->id))->fitness;
  }
  for (const std::string& init :
       std::vector<std::string>{"type: RUN_BEST run: \"rastrigin-it\"",
                                "type: GENOME_FILE genome_file: \"" + genome_file + "\""}) {
    const std::string name = init.find("RUN_BEST") != std::string::npos ? "from-run" : "from-file";
    const std::string setup =
        "name: \"" + name +
        "\"\nseed: 3\n"
        "controller { type: \"sine\" sine { harmonics: 2 symmetric: true } }\n"
        "task { type: \"rastrigin\" }\n"
        "evolution { population: 8 selection: 3 max_generations: 2 padding: COPY\n"
        "  init { " +
        init + " from_harmonics: 1 sigma: 0.000001 } }\n";
    auto run = RunCommand({kMaster, "--db", db_, "--setup", WriteSetup(dir_, setup), "--bind",
                           "tcp://127.0.0.1:0", "--local-workers", "1", "--exit-when-done"},
                          (dir_ / ("master_" + name)).string(), 60s);
    ASSERT_EQ(run.code, 0) << run.err;
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    ASSERT_TRUE(store.ok());
    auto rec = (*store)->FindRun(name);
    ASSERT_TRUE(rec.ok());
    auto gen0 = (*store)->Individuals(rec->id, 0);
    ASSERT_TRUE(gen0.ok());
    ASSERT_FALSE(gen0->empty());
    EXPECT_EQ(gen0->front().genome.size(), 51u) << name;  // 10 x (1 + 2 x 2) + 1
    auto gens = (*store)->Generations(rec->id);
    ASSERT_TRUE(gens.ok());
    EXPECT_NEAR(*gens->front().best, first_best, 1e-3) << name;
  }
}

// --- Bad network input. ---

std::string Snapshot(const std::string& db) {
  auto store = store::Store::Open(db, store::Store::Mode::kReadOnly);
  if (!store.ok()) return "unreadable: " + store.error().message;
  std::string s;
  auto runs = (*store)->Runs();
  if (!runs.ok()) return runs.error().message;
  for (const auto& r : *runs) {
    s += r.name + " " + store::StateName(r.state) + " g" + std::to_string(r.generation) + " e" +
         std::to_string(r.evaluations) + " d" + std::to_string(r.duplicates) + " s" +
         std::to_string(r.stale) + "\n";
    auto inds = (*store)->Individuals(r.id, r.generation);
    if (!inds.ok()) return inds.error().message;
    for (const auto& i : *inds)
      s += std::to_string(i.index) + ":" + store::StateName(i.status) + ":" +
           std::to_string(i.attempts) + " ";
  }
  return s;
}

TEST_F(EvolutionIT, BadMessagesLeaveTheMasterRunningAndItsStateUnchanged) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  std::this_thread::sleep_for(200ms);
  const std::string before = Snapshot(db_);

  zmq::context_t ctx(1);
  auto send_frames = [&](std::vector<std::string> frames) {
    zmq::socket_t s(ctx, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 2000);
    s.connect(endpoint_);
    for (size_t k = 0; k < frames.size(); ++k)
      s.send(zmq::buffer(frames[k]),
             k + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  };
  wire::Envelope hello;
  hello.set_version(1);
  hello.mutable_hello()->set_name("evil");
  hello.mutable_hello()->set_credit(5);
  const std::string good = hello.SerializeAsString();
  std::string random(300, '\0');
  for (size_t k = 0; k < random.size(); ++k) random[k] = static_cast<char>(k * 7919 + 13);
  wire::Envelope no_body;
  no_body.set_version(1);
  wire::Envelope huge;
  huge.set_version(1);
  huge.mutable_setup_reply()->set_text(std::string(5 << 20, 'x'));  // over our 4 MiB limit
  wire::Envelope giant = huge;
  giant.mutable_setup_reply()->set_text(std::string(20 << 20, 'x'));  // over ZeroMQ's limit

  send_frames({random});
  send_frames({good.substr(0, good.size() / 2)});  // truncated
  send_frames({no_body.SerializeAsString()});
  send_frames({std::string()});
  send_frames({good, good});  // two frames
  send_frames({huge.SerializeAsString()});
  send_frames({giant.SerializeAsString()});
  for (int k = 0; k < 200; ++k) send_frames({random.substr(0, 1 + k)});  // a flood

  // Wrong version: dropped, and answered with Reject.
  {
    zmq::socket_t s(ctx, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 0);
    s.connect(endpoint_);
    wire::Envelope v99 = hello;
    v99.set_version(99);
    const std::string bytes = v99.SerializeAsString();
    s.send(zmq::buffer(bytes), zmq::send_flags::none);
    zmq::pollitem_t items[] = {{s.handle(), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, 1, 5000ms);
    ASSERT_TRUE(items[0].revents & ZMQ_POLLIN) << "no Reject for a wrong version";
    zmq::message_t reply;
    ASSERT_TRUE(s.recv(reply, zmq::recv_flags::none));
    wire::Envelope e;
    ASSERT_TRUE(e.ParseFromArray(reply.data(), static_cast<int>(reply.size())));
    EXPECT_TRUE(e.has_reject());
    EXPECT_EQ(e.reject().master_version(), 1u);
  }

  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(master->Running()) << master->Stderr();
  auto status =
      RunCommand({kCtl, "--master", endpoint_, "status", "--json"}, (dir_ / "ctl_status").string());
  EXPECT_EQ(status.code, 0) << status.err;
  EXPECT_EQ(Snapshot(db_), before);
  const std::string log = master->Stderr();
  EXPECT_NE(log.find("malformed or truncated"), std::string::npos) << log;
  EXPECT_NE(log.find("oversized"), std::string::npos) << log;
  EXPECT_NE(log.find("protocol version 99"), std::string::npos) << log;
  EXPECT_NE(log.find("frames, expected 1"), std::string::npos) << log;

  // And it still works: real workers finish the run as if nothing had happened.
  auto a = StartWorker("a"), b = StartWorker("b");
  auto code = master->Wait(60s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << master->Stderr();
  ExpectSameAsReference(dir_, db_);
}

// Only the session holding a lease completes the item: another session's result for it, a
// repeat after the lease ended, and a result from a connection that never said hello are all
// dropped; none of them counts, is compared, or blames the holder (issue 9, measurement 2).
// Impossible numbers from the holder are rejected too, and the item is leased again.
TEST_F(EvolutionIT, ResultsCountOnlyFromTheLeaseHolderWithFiniteNumbers) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  zmq::context_t ctx(1);
  auto session = [&](const std::string& name, const std::string& build) {
    auto w = std::make_unique<HandWorker>(ctx, endpoint_);
    w->Hello(name, build);
    return w;
  };
  auto result = [](const wire::ItemKey& key, double fitness, double wall = 0.01) {
    return HandWorker::ResultFor(key, fitness, wall);
  };
  auto a = session("a", "build-A"), b = session("b", "build-B");
  const wire::Work work = a->Next(wire::Envelope::kWork).work();
  const wire::Work b_work = b->Next(wire::Envelope::kWork).work();
  ASSERT_FALSE(work.key().index() == b_work.key().index());

  // A stranger (no hello): told to say hello, nothing counted.
  HandWorker stranger(ctx, endpoint_);
  stranger.Send(result(work.key(), 509));
  stranger.Next(wire::Envelope::kRehello);
  // Another session's result for a's item: acked (forget it) but not counted.
  b->Send(result(work.key(), 509));
  b->Next(wire::Envelope::kAck);
  // The holder's impossible numbers: rejected; the item comes back to it (its only credit).
  a->Send(result(work.key(), std::numeric_limits<double>::infinity()));
  a->Next(wire::Envelope::kAck);
  const wire::Work again = a->Next(wire::Envelope::kWork).work();
  EXPECT_EQ(again.key().index(), work.key().index());
  a->Send(result(again.key(), 1.5, std::numeric_limits<double>::infinity()));
  a->Next(wire::Envelope::kAck);
  const wire::Work third = a->Next(wire::Envelope::kWork).work();
  EXPECT_EQ(third.key().index(), work.key().index());
  // The holder's finite result counts; a repeat after its lease ended does not.
  a->Send(result(third.key(), 1.5));
  a->Next(wire::Envelope::kAck);
  a->Send(result(third.key(), 1.75));
  a->Next(wire::Envelope::kAck);
  b->Send(result(work.key(), 1.75));
  b->Next(wire::Envelope::kAck);
  master->Signal(SIGTERM);
  ASSERT_EQ(master->Wait(10s), std::optional<int>(0));
  auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok());
  auto run = (*store)->FindRun("rastrigin-it");
  EXPECT_EQ(run->evaluations, 1u);
  EXPECT_EQ(run->duplicates, 0u);
  auto inds = (*store)->Individuals(run->id, 0);
  EXPECT_EQ(*(*inds)[work.key().index()].fitness, 1.5);
  EXPECT_EQ((*inds)[work.key().index()].build_id, "build-A");
  EXPECT_EQ((*inds)[b_work.key().index()].status, store::ItemStatus::kPending);
  auto events = (*store)->Events(run->id);
  ASSERT_TRUE(events.ok());
  for (const auto& e : *events) EXPECT_NE(e.kind, "nondeterminism") << e.detail;
  // Workers have rows once their name delivered a counted result: a, not b, not the stranger.
  auto workers = (*store)->Workers();
  ASSERT_TRUE(workers.ok());
  ASSERT_EQ(workers->size(), 1u);
  EXPECT_EQ((*workers)[0].name, "a");
}

// A worker whose episodes cannot run (say, it cannot load the robot) fails every item it is
// given. The run must not go on to "finish" with nothing evaluated: it pauses with the first
// error, shown by status, and a resume once the cause is fixed ends it as if nothing happened.
TEST_F(EvolutionIT, FailingEpisodesPauseTheRunWithTheFirstErrorUntilResumed) {
  auto master = StartMaster("tcp://127.0.0.1:0", true);
  zmq::context_t ctx(1);
  HandWorker broken(ctx, endpoint_);
  broken.Hello("broken", "build-B");
  for (int i = 0; i < 3; ++i) {
    const wire::Work work = broken.Next(wire::Envelope::kWork).work();
    broken.Send(HandWorker::ErrorFor(
        work, i == 0 ? "robot.model: cannot load (the first)" : "robot.model: cannot load"));
    broken.Next(wire::Envelope::kAck);
  }
  wire::Envelope goodbye;
  goodbye.set_version(1);
  goodbye.mutable_goodbye();
  broken.Send(goodbye);

  const std::string first_error = "broken: robot.model: cannot load (the first)";
  std::string status_json;
  for (int i = 0; i < 50 && status_json.find("\"paused\"") == std::string::npos; ++i) {
    std::this_thread::sleep_for(100ms);
    status_json =
        RunCommand({kCtl, "--db", db_, "status", "--json"}, (dir_ / "status").string()).out;
  }
  EXPECT_NE(status_json.find("\"paused\""), std::string::npos) << status_json;
  EXPECT_NE(status_json.find("\"error\": \"" + first_error + "\""), std::string::npos)
      << status_json;
  auto text = RunCommand({kCtl, "--db", db_, "status"}, (dir_ / "status_text").string());
  EXPECT_NE(text.out.find("paused by failures: " + first_error), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("evo-ctl resume 1"), std::string::npos) << text.out;
  {
    auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
    ASSERT_TRUE(store.ok()) << store.error().message;
    auto run = (*store)->FindRun("rastrigin-it");
    ASSERT_TRUE(run.ok());
    EXPECT_EQ(run->state, store::RunState::kPaused);
    EXPECT_EQ(run->stop_reason, "");
    EXPECT_EQ(run->error, first_error);
    EXPECT_EQ(run->evaluations, 0u);
    auto inds = (*store)->Individuals(run->id, 0);
    ASSERT_TRUE(inds.ok());
    // Paused before any individual was given up for a cause outside its genome.
    for (const auto& ind : *inds) EXPECT_EQ(ind.status, store::ItemStatus::kPending) << ind.index;
    auto events = (*store)->Events(run->id);
    ASSERT_TRUE(events.ok());
    bool error_event = false;
    for (const auto& e : *events) error_event |= e.kind == "error" && e.detail == first_error;
    EXPECT_TRUE(error_event);
  }

  // The cause fixed (a worker that can run episodes), a resume ends the run with the bits of
  // an undisturbed one.
  auto resume =
      RunCommand({kCtl, "--master", endpoint_, "resume", "1"}, (dir_ / "resume").string());
  ASSERT_EQ(resume.code, 0) << resume.err;
  auto worker = StartWorker("fixed");
  auto code = master->Wait(60s);
  ASSERT_TRUE(code.has_value()) << "master did not finish";
  EXPECT_EQ(*code, 0) << master->Stderr();
  ExpectSameAsReference(dir_, db_);
  auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok());
  EXPECT_EQ((*store)->FindRun("rastrigin-it")->error, "");
}

TEST_F(EvolutionIT, RefusesAForeignFileAndLeavesItUntouched) {
  std::ofstream(db_) << "not a database, just notes\n";
  auto r = RunCommand({kMaster, "--db", db_, "--setup", WriteSetup(dir_, kSetup), "--bind",
                       "tcp://127.0.0.1:0", "--exit-when-done"},
                      (dir_ / "master").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a SQLite database"), std::string::npos) << r.err;
  EXPECT_EQ(ReadFile(db_), "not a database, just notes\n");
}

// One short run with the physics (ODE) episode, twice: same result over the network.
TEST_F(EvolutionIT, ShortPhysicsRunIsRepeatable) {
  // QuickStep: its constraint order follows the episode seed, so the replay below needs it.
  const char* setup = R"(name: "physics-it"
seed: 5
simulation { step_seconds: 0.02 solver: QUICKSTEP solver_iterations: 40 }
controller { type: "sine" sine { harmonics: 1 symmetric: true } }
task { type: "forward" episode_seconds: 1 init_seconds: 0.2 }
evolution { population: 6 selection: 2 max_generations: 2 init { type: GAUSSIAN sigma: 0.1 } }
)";
  std::string best[2];
  for (int k = 0; k < 2; ++k) {
    const std::string db = (dir_ / ("physics" + std::to_string(k) + ".db")).string();
    auto r = RunCommand({kMaster, "--db", db, "--setup", WriteSetup(dir_, setup), "--bind",
                         "tcp://127.0.0.1:0", "--local-workers", "2", "--exit-when-done"},
                        (dir_ / ("master" + std::to_string(k))).string(), 120s);
    ASSERT_EQ(r.code, 0) << r.err;
    auto store = store::Store::Open(db, store::Store::Mode::kReadOnly);
    ASSERT_TRUE(store.ok());
    auto run = (*store)->FindRun("physics-it");
    EXPECT_EQ(run->state, store::RunState::kFinished);
    EXPECT_EQ(run->evaluations, 6u + 4u);
    auto out = RunCommand({kCtl, "--db", db, "best", "physics-it", "--json"},
                          (dir_ / ("best" + std::to_string(k))).string());
    EXPECT_EQ(out.code, 0) << out.err;
    best[k] = out.out;
  }
  EXPECT_EQ(best[0], best[1]);
  // The best replays in `evo-worker eval` with the fitness the run stored, to the bit.
  const std::string db = (dir_ / "physics0.db").string();
  const std::string genome = (dir_ / "best.genome").string();
  auto written = RunCommand({kCtl, "--db", db, "best", "physics-it", "--out", genome},
                            (dir_ / "best_out").string());
  ASSERT_EQ(written.code, 0) << written.err;
  auto stored = ParseJson(best[0]);
  ASSERT_TRUE(stored.ok()) << best[0];
  auto replay =
      RunCommand({kWorker, "eval", "--setup", WriteSetup(dir_, setup), "--genome", genome,
                  "--episode-seed", stored->at("episode_seed").get<std::string>(), "--json"},
                 (dir_ / "replay").string());
  ASSERT_EQ(replay.code, 0) << replay.err;
  auto replayed = ParseJson(replay.out);
  ASSERT_TRUE(replayed.ok()) << replay.out;
  EXPECT_EQ(DumpJson(replayed->at("fitness")), DumpJson(stored->at("fitness")));
}

// --- a setup's files travel with it (issue 13) ---------------------------------------------

const char* const kFilesPhysics = R"(seed: 5
simulation { step_seconds: 0.02 solver: QUICKSTEP solver_iterations: 40 }
controller { type: "sine" sine { harmonics: 1 symmetric: true } }
task { type: "forward" episode_seconds: 1 init_seconds: 0.2 }
evolution { population: 6 selection: 2 max_generations: 2 init { type: GAUSSIAN sigma: 0.1 } }
)";

std::string Shell(const std::string& s) { return "'" + s + "'"; }

// The URDF lies in a folder only the master reads, and is changed right after the run was
// added; the worker runs in another folder with no models folder at all. The run still ends
// with the bits of a run that names the shipped model, and its exported setup replays them.
TEST_F(EvolutionIT, SetupFilesTravelWithTheRunByContent) {
  const fs::path ref_dir = dir_ / "reference";
  fs::create_directories(ref_dir);
  const std::string ref_db = (ref_dir / "ref.db").string();
  auto ref = RunCommand({kMaster, "--db", ref_db, "--setup",
                         WriteSetup(ref_dir, std::string("name: \"files-it\"\n") + kFilesPhysics),
                         "--bind", "tcp://127.0.0.1:0", "--local-workers", "1", "--exit-when-done"},
                        (ref_dir / "master").string(), 180s);
  ASSERT_EQ(ref.code, 0) << ref.err;

  const fs::path robot_dir = dir_ / "only_the_master_reads_this";
  fs::create_directories(robot_dir);
  fs::copy_file(std::string(SIMLOID_SOURCE_DIR) + "/worker/models/bioloid.urdf",
                robot_dir / "my_robot.urdf");
  const std::string setup = WriteSetup(
      robot_dir,
      std::string("name: \"files-it\"\nrobot { model: \"my_robot.urdf\" }\n") + kFilesPhysics);
  Process master({kMaster, "--db", db_, "--bind", "tcp://127.0.0.1:0", "--endpoint-file",
                  endpoint_file_, "--exit-when-done", "--setup", setup},
                 (dir_ / "master").string());
  endpoint_ = WaitForEndpoint(endpoint_file_, master);
  ASSERT_FALSE(endpoint_.empty());
  // The run was added (its files read) before the endpoint was written.
  std::ofstream(robot_dir / "my_robot.urdf", std::ios::trunc) << "<robot name=\"changed\"/>\n";

  const fs::path elsewhere = dir_ / "worker_cwd";
  fs::create_directories(elsewhere);
  Process worker({"/bin/sh", "-c",
                  "cd " + Shell(elsewhere.string()) + " && SIMLOID_MODELS_DIR=/nonexistent exec " +
                      Shell(kWorker) + " --master " + endpoint_ + " --jobs 1 --name far"},
                 (dir_ / "far").string());
  auto code = master.Wait(180s);
  ASSERT_TRUE(code.has_value()) << "master did not finish";
  EXPECT_EQ(*code, 0) << master.Stderr();
  worker.Signal(SIGTERM);
  worker.Wait(10s);

  auto best = [&](const std::string& db, const std::string& tag) {
    auto out = RunCommand({kCtl, "--db", db, "best", "files-it", "--json"}, (dir_ / tag).string());
    EXPECT_EQ(out.code, 0) << out.err;
    return out.out;
  };
  const std::string far_best = best(db_, "best_far");
  EXPECT_EQ(far_best, best(ref_db, "best_ref"));

  // Exported with its files, the setup replays the stored best to the bit, again with no
  // models folder.
  const fs::path out = dir_ / "export";
  auto exported = RunCommand({kCtl, "--db", db_, "export-setup", "files-it", "--out", out.string()},
                             (dir_ / "export_cmd").string());
  ASSERT_EQ(exported.code, 0) << exported.err;
  const std::string genome = (dir_ / "best.genome").string();
  ASSERT_EQ(RunCommand({kCtl, "--db", db_, "best", "files-it", "--out", genome},
                       (dir_ / "best_out").string())
                .code,
            0);
  auto stored = ParseJson(far_best);
  ASSERT_TRUE(stored.ok()) << far_best;
  auto replay =
      RunCommand({"/bin/sh", "-c",
                  "cd " + Shell(elsewhere.string()) + " && SIMLOID_MODELS_DIR=/nonexistent exec " +
                      Shell(kWorker) + " eval --setup " + Shell((out / "setup.pbtxt").string()) +
                      " --genome " + Shell(genome) + " --episode-seed " +
                      stored->at("episode_seed").get<std::string>() + " --json"},
                 (dir_ / "replay").string(), 60s);
  ASSERT_EQ(replay.code, 0) << replay.err;
  auto replayed = ParseJson(replay.out);
  ASSERT_TRUE(replayed.ok()) << replay.out;
  EXPECT_EQ(DumpJson(replayed->at("fitness")), DumpJson(stored->at("fitness")));
}

TEST_F(EvolutionIT, MissingOrOversizedSetupFileRefusesTheRun) {
  auto add = [&](const std::string& model, const std::string& tag) {
    return RunCommand(
        {kMaster, "--db", db_, "--setup", WriteSetup(dir_, "robot { model: \"" + model + "\" }\n"),
         "--bind", "tcp://127.0.0.1:0", "--exit-when-done"},
        (dir_ / tag).string());
  };
  auto missing = add("/nonexistent/robot.urdf", "missing");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("robot.model: /nonexistent/robot.urdf: cannot read"),
            std::string::npos)
      << missing.err;

  const std::string big = (dir_ / "big.urdf").string();
  std::ofstream(big) << std::string((size_t{1} << 20) + 1, ' ');
  auto oversized = add(big, "oversized");
  EXPECT_EQ(oversized.code, 2);
  EXPECT_NE(oversized.err.find("robot.model: " + big + ": 1048577 bytes, more than the 1048576"),
            std::string::npos)
      << oversized.err;

  auto store = store::Store::Open(db_, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok()) << store.error().message;
  auto runs = (*store)->Runs();
  ASSERT_TRUE(runs.ok());
  EXPECT_TRUE(runs->empty());
}

}  // namespace
}  // namespace simloid::testing
