// Input that a stranger or a careless operator gives the master and evo-ctl, over 127.0.0.1:
// none of it may end a process with anything but a message (exit 2 for bad CLI input) or
// change stored state.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "tests/integration/process.h"

namespace simloid::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = SIMLOID_BIN_DIR;
const std::string kMaster = kBin + "/evo-master";
const std::string kCtl = kBin + "/evo-ctl";

const char* const kSetup = R"(name: "hostile-it"
seed: 7
controller { type: "sine" sine { harmonics: 1 symmetric: true } }
task { type: "rastrigin" }
evolution { population: 8 selection: 2 max_generations: 3 padding: CROSSOVER }
)";

class HostileInputIT : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("simloid_hostile_" + std::to_string(getpid())) /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "evo.db").string();
    setup_ = (dir_ / "setup.pbtxt").string();
    std::ofstream(setup_) << kSetup;
  }

  std::unique_ptr<Process> StartMaster() {
    const std::string endpoint_file = (dir_ / "endpoint").string();
    auto p = std::make_unique<Process>(
        std::vector<std::string>{kMaster, "--db", db_, "--setup", setup_, "--bind",
                                 "tcp://127.0.0.1:0", "--endpoint-file", endpoint_file},
        (dir_ / "master").string());
    endpoint_ = WaitForEndpoint(endpoint_file, *p);
    EXPECT_FALSE(endpoint_.empty()) << p->Stderr();
    return p;
  }

  Output Ctl(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), kCtl);
    return RunCommand(args, (dir_ / log).string());
  }

  fs::path dir_;
  std::string db_, setup_, endpoint_;
};

// Run keys that look like numbers but are none: too large for int64, or other spellings.
const std::vector<std::string> kOddKeys = {"99999999999999999999999",
                                           "9223372036854775808",
                                           "00000000000000000000000000001x",
                                           "-1",
                                           " 1",
                                           ""};

TEST_F(HostileInputIT, OddRunKeysAreAnsweredNeverEndTheMaster) {
  auto master = StartMaster();
  ASSERT_FALSE(endpoint_.empty());
  int n = 0;
  for (const std::string& key : kOddKeys) {
    for (const char* command : {"best", "history", "pause", "resume", "stop", "set"}) {
      std::vector<std::string> args = {"--master", endpoint_, command, key};
      if (std::string(command) == "set") args.push_back("evolution.gene_mutation_sigma=0.1");
      const Output r = Ctl(args, "ctl" + std::to_string(++n));
      EXPECT_EQ(r.code, 2) << command << " '" << key << "': " << r.err;
      EXPECT_NE(r.err.find("no "), std::string::npos) << command << " '" << key << "': " << r.err;
      ASSERT_TRUE(master->Running()) << "after " << command << " '" << key << "'\n"
                                     << master->Stderr();
    }
  }
  // The real run is untouched by all that and still answers.
  const Output status = Ctl({"--master", endpoint_, "status", "--json"}, "status");
  EXPECT_EQ(status.code, 0) << status.err;
  EXPECT_NE(status.out.find("\"state\": \"running\""), std::string::npos) << status.out;
  master->Signal(SIGTERM);
  EXPECT_EQ(master->Wait(20s), std::optional<int>(0)) << master->Stderr();

  // The same keys against the file.
  for (const std::string& key : kOddKeys) {
    for (const char* command : {"best", "history"}) {
      const Output r = Ctl({"--db", db_, command, key}, "db" + std::to_string(++n));
      EXPECT_EQ(r.code, 2) << command << " '" << key << "': " << r.err;
      EXPECT_NE(r.err.find("no run named or numbered"), std::string::npos) << r.err;
    }
  }
}

TEST_F(HostileInputIT, MasterRefusesSetWithoutSetup) {
  const Output r = RunCommand({kMaster, "--db", db_, "--set", "evolution.population=4"},
                              (dir_ / "master").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--set"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--setup"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(db_)) << "a refused command created the database";
}

// A finished database on a read-only mount (a backup, a volume mounted read-only): evo-ctl
// reads it as it reads a writable one. The mount is made in a private mount namespace.
TEST_F(HostileInputIT, CtlReadsADatabaseOnAReadOnlyMount) {
  const Output run = RunCommand({kMaster, "--db", db_, "--setup", setup_, "--bind",
                                 "tcp://127.0.0.1:0", "--local-workers", "1", "--exit-when-done"},
                                (dir_ / "run").string(), 60s);
  ASSERT_EQ(run.code, 0) << run.err;
  const Output writable = Ctl({"--db", db_, "best", "hostile-it", "--json"}, "writable");
  ASSERT_EQ(writable.code, 0) << writable.err;

  const std::string folder = dir_.string();
  auto on_read_only_mount = [&](const std::string& command, const std::string& log) {
    return RunCommand({"/usr/bin/unshare", "-m", "/bin/sh", "-c",
                       "mount --bind -o ro '" + folder + "' '" + folder + "' && " + command},
                      (dir_ / log).string());
  };
  const Output probe = on_read_only_mount("! touch '" + folder + "/probe'", "probe");
  if (probe.code != 0)
    GTEST_SKIP() << "cannot make a read-only mount here (needs root): " << probe.err;

  const Output best = on_read_only_mount(
      "exec '" + kCtl + "' --db '" + db_ + "' best hostile-it --json", "ro_best");
  EXPECT_EQ(best.code, 0) << best.err;
  EXPECT_EQ(best.out, writable.out);
  const Output status =
      on_read_only_mount("exec '" + kCtl + "' --db '" + db_ + "' status --json", "ro_status");
  EXPECT_EQ(status.code, 0) << status.err;
  EXPECT_NE(status.out.find("\"state\": \"finished\""), std::string::npos) << status.out;
}

}  // namespace
}  // namespace simloid::testing
