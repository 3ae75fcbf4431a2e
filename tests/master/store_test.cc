#include "master/store/store.h"

#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

namespace simloid::store {
namespace {

namespace fs = std::filesystem;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("store_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  static std::string Bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // Files in the folder: a refused file must not get -wal/-shm/-journal companions either.
  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  static void Sql(const std::string& path, const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    char* err = nullptr;
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << err;
    sqlite3_close(db);
  }
  void ExpectRefusedUntouched(const std::string& path, const std::string& why) {
    const std::string before = Bytes(path);
    const auto listing = Listing();
    for (auto mode : {Store::Mode::kReadWrite, Store::Mode::kReadOnly}) {
      auto s = Store::Open(path, mode);
      ASSERT_FALSE(s.ok());
      EXPECT_NE(s.error().message.find(why), std::string::npos) << s.error().message;
      EXPECT_NE(s.error().message.find(path), std::string::npos) << s.error().message;
    }
    EXPECT_EQ(Bytes(path), before);
    EXPECT_EQ(Listing(), listing);
  }

  RunRecord SampleRun() {
    RunRecord r;
    r.name = "sphere";
    r.setup_text = "name: \"sphere\"";
    r.setup_hash = "abc";
    r.seed = 0xfedcba9876543210ULL;  // above INT64_MAX: stored as its two's complement
    r.created_at = UnixNow();
    return r;
  }

  fs::path dir_;
};

TEST_F(StoreTest, NewDatabaseRoundTripsBitForBit) {
  const std::string path = Path("a.db");
  std::vector<double> genome = {0.1, -0.0, 1e-300, std::nextafter(1.0, 2.0), -3.14159};
  int64_t run;
  {
    auto s = Store::Open(path, Store::Mode::kReadWrite);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ((*s)->schema_version(), kSchemaVersion);
    ASSERT_TRUE((*s)->Begin().ok());
    auto id = (*s)->AddRun(SampleRun());
    ASSERT_TRUE(id.ok()) << id.error().message;
    run = *id;
    GenerationRecord g;
    g.started_at = UnixNow();
    ASSERT_TRUE((*s)->PutGeneration(run, g).ok());
    IndividualRecord i;
    i.index = 3;
    i.genome = genome;
    i.origin = "init";
    i.episode_seed = UINT64_MAX;
    ASSERT_TRUE((*s)->InsertIndividual(run, 0, i).ok());
    i.status = ItemStatus::kDone;
    i.fitness = 0.30000000000000004;
    i.worker = "w/1";
    i.attempts = 2;
    i.episode_fitness = {0.1, -0.0, 2.5};  // robust fitness: each of K episodes (schema 4)
    ASSERT_TRUE((*s)->UpdateIndividualResult(run, 0, i).ok());
    ASSERT_TRUE((*s)->Commit().ok());
  }
  auto s = Store::Open(path, Store::Mode::kReadOnly);
  ASSERT_TRUE(s.ok()) << s.error().message;
  auto found = (*s)->FindRun("sphere");
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->seed, 0xfedcba9876543210ULL);
  EXPECT_EQ((*s)->FindRun(std::to_string(run))->name, "sphere");
  EXPECT_FALSE((*s)->FindRun("nope").ok());
  auto inds = (*s)->Individuals(run, 0);
  ASSERT_TRUE(inds.ok());
  ASSERT_EQ(inds->size(), 1u);
  const auto& i = inds->front();
  ASSERT_EQ(i.genome.size(), genome.size());
  EXPECT_EQ(std::memcmp(i.genome.data(), genome.data(), 8 * genome.size()), 0);
  EXPECT_EQ(*i.fitness, 0.30000000000000004);
  EXPECT_EQ(i.episode_seed, UINT64_MAX);
  EXPECT_EQ(i.attempts, 2u);
  ASSERT_EQ(i.episode_fitness.size(), 3u);
  EXPECT_EQ(i.episode_fitness[2], 2.5);
  EXPECT_TRUE(std::signbit(i.episode_fitness[1]));
  EXPECT_FALSE((*s)->Begin().ok());  // read-only
}

TEST_F(StoreTest, OptimizerStateRoundTripsAsBytes) {
  const std::string path = Path("state.db");
  const std::string state(
      "\x00\x01\xff"
      "CMA\x00",
      7);
  auto s = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_TRUE((*s)->Begin().ok());
  RunRecord r = SampleRun();
  r.algorithm = "CMA_ES";
  r.sigma = 0.25;
  r.restarts = 2;
  auto run = (*s)->AddRun(r);
  ASSERT_TRUE(run.ok());
  GenerationRecord g;
  g.optimizer_state = state;
  g.sigma = 0.125;
  ASSERT_TRUE((*s)->PutGeneration(*run, g).ok());
  ASSERT_TRUE((*s)->Commit().ok());
  auto back = (*s)->OptimizerState(*run, 0);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, state);
  auto gens = (*s)->Generations(*run);
  ASSERT_TRUE(gens.ok());
  EXPECT_EQ(gens->at(0).sigma.value_or(0), 0.125);
  auto found = (*s)->FindRun(std::to_string(*run));
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->algorithm, "CMA_ES");
  EXPECT_EQ(found->sigma.value_or(0), 0.25);
  EXPECT_EQ(found->restarts, 2u);
}

TEST_F(StoreTest, NanFitnessIsStoredAsNull) {
  const std::string path = Path("nan.db");
  auto s = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE((*s)->Begin().ok());
  int64_t run = *(*s)->AddRun(SampleRun());
  IndividualRecord i;
  i.origin = "init";
  i.fitness = std::nan("");
  i.status = ItemStatus::kFailed;
  ASSERT_TRUE((*s)->InsertIndividual(run, 0, i).ok());
  ASSERT_TRUE((*s)->Commit().ok());
  EXPECT_FALSE((*(*s)->Individuals(run, 0))[0].fitness.has_value());
}

TEST_F(StoreTest, RefusesRandomBytes) {
  const std::string path = Path("random.db");
  std::mt19937 rng(1);
  std::string junk(8192, '\0');
  for (char& c : junk) c = static_cast<char>(rng());
  std::ofstream(path, std::ios::binary) << junk;
  ExpectRefusedUntouched(path, "not a SQLite database");
}

TEST_F(StoreTest, RefusesATextFile) {
  const std::string path = Path("notes.txt");
  std::ofstream(path) << "my notes\n";
  ExpectRefusedUntouched(path, "not a SQLite database");
}

TEST_F(StoreTest, RefusesSomeoneElsesSqliteDatabase) {
  const std::string path = Path("other.db");
  Sql(path,
      "CREATE TABLE customers(id INTEGER PRIMARY KEY, name TEXT);"
      "INSERT INTO customers(name) VALUES('ada');");
  ExpectRefusedUntouched(path, "not a Simloid evolution database");
}

TEST_F(StoreTest, RefusesSomeoneElsesWalDatabase) {
  const std::string path = Path("otherwal.db");
  Sql(path, "PRAGMA journal_mode=WAL; CREATE TABLE t(x); INSERT INTO t VALUES(1);");
  ExpectRefusedUntouched(path, "not a Simloid evolution database");
}

TEST_F(StoreTest, RefusesANewerSchema) {
  const std::string path = Path("newer.db");
  ASSERT_TRUE(Store::CreateAtVersionForTest(path, kSchemaVersion).ok());
  Sql(path, "PRAGMA user_version = " + std::to_string(kSchemaVersion + 1));
  ExpectRefusedUntouched(path, "newer evo-master");
}

TEST_F(StoreTest, RefusesADamagedDatabase) {
  const std::string path = Path("damaged.db");
  {
    auto s = Store::Open(path, Store::Mode::kReadWrite);
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE((*s)->Begin().ok());
    int64_t run = *(*s)->AddRun(SampleRun());
    for (uint32_t k = 0; k < 400; ++k) {
      IndividualRecord i;
      i.index = k;
      i.genome.assign(50, 0.5);
      i.origin = "init";
      ASSERT_TRUE((*s)->InsertIndividual(run, 0, i).ok());
    }
    ASSERT_TRUE((*s)->Commit().ok());
  }  // closing checkpoints the WAL into the file
  std::string bytes = Bytes(path);
  ASSERT_GT(bytes.size(), 16384u);
  // Scribble over pages 3 and 4 (b-tree pages), leaving the header intact.
  for (size_t k = 8192; k < 16384; ++k) bytes[k] = static_cast<char>(0xA5 ^ k);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  const std::string before = Bytes(path);
  auto s = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("damaged"), std::string::npos) << s.error().message;
  EXPECT_EQ(Bytes(path), before);
}

TEST_F(StoreTest, MigratesForwardKeepingData) {
  const std::string path = Path("v1.db");
  ASSERT_TRUE(Store::CreateAtVersionForTest(path, 1).ok());
  Sql(path,
      "INSERT INTO runs(id, name, setup_text, setup_hash, seed, state, created_at) "
      "VALUES(7, 'old', 'x', 'h', 5, 'running', 1.0);"
      "INSERT INTO generations(run_id, generation, state, best, mean, min, best_index, "
      "started_at) VALUES(7, 0, 'done', 2.5, 1.5, 0.5, 3, 1.0);");
  {
    auto s = Store::Open(path, Store::Mode::kReadOnly);  // ctl does not migrate
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("older"), std::string::npos);
  }
  auto s = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ((*s)->schema_version(), kSchemaVersion);
  auto run = (*s)->FindRun("7");
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(run->name, "old");
  EXPECT_EQ(run->state, RunState::kRunning);  // the stored text, read as the enum
  EXPECT_EQ(run->best_fitness.value_or(0), 2.5);
  EXPECT_EQ(run->mean_fitness.value_or(0), 1.5);
  // Schema 3: runs from before the optimizer seam were GA runs with no stored state.
  EXPECT_EQ(run->algorithm, "GA");
  EXPECT_FALSE(run->sigma.has_value());
  auto state = (*s)->OptimizerState(7, 0);
  ASSERT_TRUE(state.ok()) << state.error().message;
  EXPECT_TRUE(state->empty());
  EXPECT_FALSE((*s)->OptimizerState(7, 1).ok());
  auto events = (*s)->Events(std::nullopt);
  ASSERT_TRUE(events.ok());
  ASSERT_FALSE(events->empty());
  EXPECT_EQ(events->back().kind, "migrate");
}

// States are stored as their names; a name no store writes (the schema's CHECK bypassed) is an
// Error naming the file and the column, not a guess.
TEST_F(StoreTest, UnknownStateTextIsAnErrorNamingTheColumn) {
  const std::string path = Path("state.db");
  {
    auto s = Store::Open(path, Store::Mode::kReadWrite);
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE((*s)->Begin().ok());
    ASSERT_TRUE((*s)->AddRun(SampleRun()).ok());
    ASSERT_TRUE((*s)->Commit().ok());
  }
  Sql(path, "PRAGMA ignore_check_constraints = ON; UPDATE runs SET state = 'sleeping';");
  auto s = Store::Open(path, Store::Mode::kReadOnly);
  ASSERT_TRUE(s.ok()) << s.error().message;
  auto runs = (*s)->Runs();
  ASSERT_FALSE(runs.ok());
  EXPECT_NE(runs.error().message.find(path), std::string::npos) << runs.error().message;
  EXPECT_NE(runs.error().message.find("runs.state: unknown value 'sleeping'"), std::string::npos)
      << runs.error().message;
  EXPECT_FALSE((*s)->FindRun("sphere").ok());
}

// A transaction is all or nothing even when the process dies inside it (kill -9 after the
// writes, before COMMIT).
TEST_F(StoreTest, TransactionIsAtomicAcrossAKill) {
  const std::string path = Path("atomic.db");
  {
    auto s = Store::Open(path, Store::Mode::kReadWrite);
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE((*s)->Begin().ok());
    ASSERT_TRUE((*s)->AddRun(SampleRun()).ok());
    ASSERT_TRUE((*s)->Commit().ok());
  }
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto s = Store::Open(path, Store::Mode::kReadWrite);
    if (!s.ok()) _exit(3);
    // A write that fails exits instead of being killed, which fails the test below: the
    // transaction must really hold the writes when the kill comes.
    if (!(*s)->Begin().ok() || !(*s)->AddRun(SampleRun()).ok()) _exit(5);
    GenerationRecord g;
    if (!(*s)->PutGeneration(1, g).ok()) _exit(6);
    for (uint32_t k = 0; k < 2000; ++k) {
      IndividualRecord i;
      i.index = k;
      i.genome.assign(100, 1.0);
      i.origin = "init";
      if (!(*s)->InsertIndividual(1, 0, i).ok()) _exit(7);
    }
    kill(getpid(), SIGKILL);
    _exit(4);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  auto s = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ((*s)->Runs()->size(), 1u);
  EXPECT_TRUE((*s)->Individuals(1, 0)->empty());
  EXPECT_TRUE((*s)->Generations(1)->empty());
}

TEST_F(StoreTest, OnlyOneWriter) {
  const std::string path = Path("lock.db");
  auto a = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_TRUE(a.ok());
  auto b = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("another evo-master"), std::string::npos);
}

// evo-ctl reads while the master sits inside a write transaction: neither waits.
TEST_F(StoreTest, ReadersDoNotBlockTheWriter) {
  const std::string path = Path("wal.db");
  auto w = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE((*w)->Begin().ok());
  ASSERT_TRUE((*w)->AddRun(SampleRun()).ok());
  ASSERT_TRUE((*w)->Commit().ok());
  ASSERT_TRUE((*w)->Begin().ok());
  ASSERT_TRUE((*w)->AddRun(SampleRun()).ok());
  auto r = Store::Open(path, Store::Mode::kReadOnly);
  ASSERT_TRUE(r.ok()) << r.error().message;
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ((*r)->Runs()->size(), 1u);  // sees the last commit only
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(500));
  ASSERT_TRUE((*w)->Commit().ok());
  EXPECT_EQ((*r)->Runs()->size(), 2u);
}

TEST_F(StoreTest, BestPrefersHighestThenEarliest) {
  const std::string path = Path("best.db");
  auto s = Store::Open(path, Store::Mode::kReadWrite);
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE((*s)->Begin().ok());
  int64_t run = *(*s)->AddRun(SampleRun());
  EXPECT_FALSE((*(*s)->Best(run)).has_value());
  for (uint64_t gen = 0; gen < 3; ++gen) {
    for (uint32_t k = 0; k < 2; ++k) {
      IndividualRecord i;
      i.index = k;
      i.genome = {double(gen), double(k)};
      i.origin = "init";
      ASSERT_TRUE((*s)->InsertIndividual(run, gen, i).ok());
    }
    GenerationRecord g;
    g.generation = gen;
    g.state = GenerationState::kDone;
    g.best = gen == 0 ? 1.0 : 2.0;
    g.best_index = gen == 0 ? 0 : 1;
    ASSERT_TRUE((*s)->PutGeneration(run, g).ok());
  }
  ASSERT_TRUE((*s)->Commit().ok());
  auto best = (*s)->Best(run);
  ASSERT_TRUE(best.ok() && best->has_value());
  EXPECT_EQ((*best)->generation, 1u);
  EXPECT_EQ((*best)->index, 1u);
  EXPECT_EQ((*best)->genome, (std::vector<double>{1.0, 1.0}));
}

// The run's best so far is the best of the completed generations only: a generation still
// being evaluated has no best yet, and a later, worse generation does not lower it.
TEST_F(StoreTest, BestSoFarIsTheBestOfTheCompletedGenerations) {
  auto s = Store::Open(Path("best.db"), Store::Mode::kReadWrite);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_TRUE((*s)->Begin().ok());
  auto run = (*s)->AddRun(SampleRun());
  ASSERT_TRUE(run.ok());
  EXPECT_FALSE((*s)->FindRun("sphere")->best_so_far.has_value());
  const double bests[] = {2.0, 3.5, 1.0, 9.0};
  for (uint64_t k = 0; k < 4; ++k) {
    GenerationRecord g;
    g.generation = k;
    g.best = bests[k];
    g.state = k < 3 ? GenerationState::kDone : GenerationState::kEvaluating;
    ASSERT_TRUE((*s)->PutGeneration(*run, g).ok());
  }
  ASSERT_TRUE((*s)->Commit().ok());
  auto found = (*s)->FindRun("sphere");
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(found->best_so_far, std::optional<double>(3.5));
  auto all = (*s)->Runs();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->at(0).best_so_far, std::optional<double>(3.5));
}

}  // namespace
}  // namespace simloid::store
