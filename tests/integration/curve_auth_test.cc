// CURVE over 127.0.0.1 with real evo-master, evo-worker and evo-ctl: only keys in the master's
// folders get answers, only operator keys change runs, and key files added or removed take
// effect while the master runs.
#include <signal.h>
#include <sys/stat.h>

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
const std::string kWorker = kBin + "/evo-worker";
const std::string kCtl = kBin + "/evo-ctl";

const char* const kSetup = R"(name: "curve-it"
seed: 11
controller { type: "sine" sine { harmonics: 1 symmetric: true } }
task { type: "rastrigin" }
evolution { population: 8 selection: 2 max_generations: 4 padding: CROSSOVER }
)";

class CurveAuthIT : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("simloid_curve_" + std::to_string(getpid())) /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    keys_ = (dir_ / "keys").string();
    db_ = (dir_ / "evo.db").string();
    setup_ = (dir_ / "setup.pbtxt").string();
    std::ofstream(setup_) << kSetup;
  }

  Output Run(std::vector<std::string> argv, const std::string& log) {
    return RunCommand(argv, (dir_ / log).string());
  }

  std::unique_ptr<Process> StartMaster(std::vector<std::string> extra) {
    const std::string endpoint_file = (dir_ / "endpoint").string();
    std::vector<std::string> argv = {kMaster,
                                     "--db",
                                     db_,
                                     "--setup",
                                     setup_,
                                     "--bind",
                                     "tcp://127.0.0.1:0",
                                     "--endpoint-file",
                                     endpoint_file,
                                     "--exit-when-done"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    auto p = std::make_unique<Process>(argv, (dir_ / "master").string());
    endpoint_ = WaitForEndpoint(endpoint_file, *p);
    EXPECT_FALSE(endpoint_.empty()) << p->Stderr();
    return p;
  }

  // evo-ctl against the master with the given key options.
  Output Ctl(std::vector<std::string> key_args, std::vector<std::string> command,
             const std::string& log) {
    std::vector<std::string> argv = {kCtl, "--master", endpoint_, "--timeout", "2"};
    argv.insert(argv.end(), key_args.begin(), key_args.end());
    argv.insert(argv.end(), command.begin(), command.end());
    return Run(argv, log);
  }

  fs::path dir_;
  std::string keys_, db_, setup_, endpoint_;
};

TEST_F(CurveAuthIT, KeygenLaysOutTheKeyDirectory) {
  const Output first = Run({kCtl, "keygen", "--out", keys_}, "keygen1");
  ASSERT_EQ(first.code, 0) << first.err;
  for (const char* f : {"server.key", "server.key_secret", "worker.key_secret",
                        "operator.key_secret", "workers/worker.key", "operators/operator.key"})
    EXPECT_TRUE(fs::exists(fs::path(keys_) / f)) << f;
  struct stat st {};
  ASSERT_EQ(stat((fs::path(keys_) / "server.key_secret").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(ReadFile(keys_ + "/workers/worker.key").find("secret-key"), std::string::npos);

  const std::string server_before = ReadFile(keys_ + "/server.key_secret");
  // Again without names: nothing to add, nothing overwritten.
  EXPECT_EQ(Run({kCtl, "keygen", "--out", keys_}, "keygen2").code, 2);
  // A name that exists is refused, a new one added.
  const Output again = Run({kCtl, "keygen", "--out", keys_, "--worker", "worker"}, "keygen3");
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("exists"), std::string::npos) << again.err;
  EXPECT_EQ(Run({kCtl, "keygen", "--out", keys_, "--worker", "w2"}, "keygen4").code, 0);
  EXPECT_TRUE(fs::exists(fs::path(keys_) / "workers/w2.key"));
  EXPECT_EQ(ReadFile(keys_ + "/server.key_secret"), server_before);
}

TEST_F(CurveAuthIT, OnlyAdmittedKeysAreServedAndOnlyOperatorsControl) {
  ASSERT_EQ(Run({kCtl, "keygen", "--out", keys_}, "keygen").code, 0);
  // A stranger: a valid pair of its own and the right server key, but not admitted.
  const std::string stranger = (dir_ / "stranger").string();
  ASSERT_EQ(Run({kCtl, "keygen", "--out", stranger}, "keygen_stranger").code, 0);
  auto master = StartMaster({"--keys", keys_});
  ASSERT_FALSE(endpoint_.empty());

  const std::vector<std::string> as_worker = {"--server-key", keys_ + "/server.key", "--key",
                                              keys_ + "/worker.key_secret"};
  const std::vector<std::string> as_operator = {"--keys", keys_};
  const std::vector<std::string> as_stranger = {"--server-key", keys_ + "/server.key", "--key",
                                                stranger + "/operator.key_secret"};

  // No keys, or keys the master does not admit: no answer at all.
  EXPECT_NE(Ctl({}, {"status"}, "plain").code, 0);
  const Output refused = Ctl(as_stranger, {"pause", "curve-it"}, "stranger");
  EXPECT_NE(refused.code, 0);
  EXPECT_NE(refused.err.find("no reply"), std::string::npos) << refused.err;

  // A worker key reads but does not control.
  EXPECT_EQ(Ctl(as_worker, {"status"}, "worker_status").code, 0);
  const Output denied = Ctl(as_worker, {"pause", "curve-it"}, "worker_pause");
  EXPECT_EQ(denied.code, 2);
  EXPECT_NE(denied.err.find("permission denied"), std::string::npos) << denied.err;
  const Output denied_set =
      Ctl(as_worker, {"set", "curve-it", "evolution.gene_mutation_sigma=0.2"}, "worker_set");
  EXPECT_EQ(denied_set.code, 2);

  // An operator controls.
  EXPECT_EQ(Ctl(as_operator, {"pause", "curve-it"}, "op_pause").code, 0);
  const Output paused = Ctl(as_operator, {"status", "--json"}, "op_status");
  EXPECT_NE(paused.out.find("\"state\": \"paused\""), std::string::npos) << paused.out;

  // A key added while the master runs is admitted at once; removed, it is refused at once.
  ASSERT_EQ(Run({kCtl, "keygen", "--out", keys_, "--operator", "op2"}, "keygen_op2").code, 0);
  const std::vector<std::string> as_op2 = {"--server-key", keys_ + "/server.key", "--key",
                                           keys_ + "/op2.key_secret"};
  EXPECT_EQ(Ctl(as_op2, {"resume", "curve-it"}, "op2_resume").code, 0);
  fs::remove(fs::path(keys_) / "operators/op2.key");
  EXPECT_NE(Ctl(as_op2, {"pause", "curve-it"}, "op2_removed").code, 0);

  // A keyed worker finishes the run; the stranger's worker gets nothing.
  auto intruder = std::make_unique<Process>(
      std::vector<std::string>{kWorker, "--master", endpoint_, "--jobs", "1", "--name", "intruder",
                               "--server-key", keys_ + "/server.key", "--key",
                               stranger + "/worker.key_secret"},
      (dir_ / "intruder").string());
  auto worker =
      std::make_unique<Process>(std::vector<std::string>{kWorker, "--master", endpoint_, "--jobs",
                                                         "1", "--name", "w", "--keys", keys_},
                                (dir_ / "worker").string());
  const auto code = master->Wait(60s);
  ASSERT_TRUE(code.has_value()) << master->Stderr();
  EXPECT_EQ(*code, 0) << master->Stderr();
  const std::string log = master->Stderr();
  EXPECT_NE(log.find("refused a connection"), std::string::npos) << log;
  EXPECT_NE(log.find("control needs an operator key"), std::string::npos) << log;

  const Output status = Run({kCtl, "--db", db_, "status", "--json"}, "final");
  EXPECT_NE(status.out.find("\"state\": \"finished\""), std::string::npos) << status.out;
  intruder->Signal(SIGTERM);
  worker->Signal(SIGTERM);
  intruder->Wait(10s);
  worker->Wait(10s);
  EXPECT_EQ(ReadFile((dir_ / "intruder.err").string()).find("attached"), std::string::npos);
}

TEST_F(CurveAuthIT, WithoutKeysOnlyLoopbackUnlessInsecure) {
  const Output refused =
      Run({kMaster, "--db", db_, "--setup", setup_, "--bind", "tcp://0.0.0.0:0"}, "refused");
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("without keys"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--insecure"), std::string::npos) << refused.err;
  // With --insecure the check passes and says so; this address (TEST-NET-3, RFC 5737) is on no
  // interface here, so the bind then fails and nothing listens beyond loopback.
  const Output insecure =
      Run({kMaster, "--db", db_, "--setup", setup_, "--bind", "tcp://203.0.113.7:0", "--insecure"},
          "insecure");
  EXPECT_EQ(insecure.code, 2);
  EXPECT_NE(insecure.err.find("WITHOUT authentication"), std::string::npos) << insecure.err;
  EXPECT_NE(insecure.err.find("cannot listen"), std::string::npos) << insecure.err;
}

TEST_F(CurveAuthIT, BadKeyFilesAreNamed) {
  ASSERT_EQ(Run({kCtl, "keygen", "--out", keys_}, "keygen").code, 0);
  // A public certificate where a pair is needed, and a damaged file.
  const Output pub = Run({kWorker, "--master", "tcp://127.0.0.1:1", "--server-key",
                          keys_ + "/server.key", "--key", keys_ + "/workers/worker.key"},
                         "public");
  EXPECT_EQ(pub.code, 2);
  EXPECT_NE(pub.err.find("workers/worker.key: secret-key"), std::string::npos) << pub.err;
  std::ofstream(keys_ + "/server.key_secret") << "curve\n    public-key = \"short\"\n";
  const Output master =
      Run({kMaster, "--db", db_, "--setup", setup_, "--bind", "tcp://127.0.0.1:0", "--keys", keys_},
          "master");
  EXPECT_EQ(master.code, 2);
  EXPECT_NE(master.err.find("server.key_secret: public-key"), std::string::npos) << master.err;
}

}  // namespace
}  // namespace simloid::testing
