// A run beside a hostile crowd, over 127.0.0.1: 2,000 connections that send garbage, results for
// items they do not hold, impossible numbers and absurd credit, next to one honest worker. The
// run must finish with the same bits as an undisturbed one, blame nobody, and the master's
// memory must stay bounded.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "master/store/store.h"
#include "proto/protocol.pb.h"
#include "tests/integration/process.h"

namespace simloid::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = SIMLOID_BIN_DIR;

const char* const kSetup = R"(name: "soak-it"
seed: 2006
controller { type: "sine" sine { harmonics: 1 symmetric: true } }
task { type: "rastrigin" }
evolution { population: 12 selection: 4 max_generations: 10 padding: CROSSOVER }
)";

constexpr int kHostileConnections = 2000;
// The master's resident memory may grow by at most this much over the soak (measured: about
// 6 MB; before bounding it grew 13 -> 42 MB over 2,000 connections and kept rising).
constexpr long kMaxRssGrowthKb = 24 * 1024;

long RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

std::string Best(const fs::path& dir, const std::string& db, const std::string& log) {
  const Output r = RunCommand({kBin + "/evo-ctl", "--db", db, "best", "soak-it", "--json"},
                              (dir / log).string());
  EXPECT_EQ(r.code, 0) << r.err;
  return r.out;
}

std::string History(const fs::path& dir, const std::string& db, const std::string& log) {
  const Output r =
      RunCommand({kBin + "/evo-ctl", "--db", db, "history", "soak-it"}, (dir / log).string());
  EXPECT_EQ(r.code, 0) << r.err;
  return r.out;
}

std::string Envelope(const std::function<void(wire::Envelope&)>& fill) {
  wire::Envelope e;
  e.set_version(1);
  fill(e);
  return e.SerializeAsString();
}

// The adversarial messages of issue 9, by connection number.
std::string Hostile(int k, uint64_t generation) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto result = [&](double fitness, double wall) {
    return Envelope([&](wire::Envelope& e) {
      e.mutable_result()->mutable_key()->set_run(1);
      e.mutable_result()->mutable_key()->set_generation(generation);
      e.mutable_result()->mutable_key()->set_index(static_cast<uint32_t>(k % 12));
      e.mutable_result()->set_fitness(fitness);
      e.mutable_result()->set_wall_seconds(wall);
      e.mutable_result()->set_credit(UINT32_MAX);
    });
  };
  switch (k % 10) {
    case 0: return std::string(1 + k % 300, static_cast<char>(k * 31));  // garbage
    case 1: return result(509, 0.001);  // a plausible result for an item it does not hold
    case 2: return result(nan, 0.001);
    case 3: return result(inf, 0.001);
    case 4: return result(-1e308, 0.001);
    case 5: return result(1.0, inf);
    case 6: return Envelope([](wire::Envelope& e) { e.mutable_credit()->set_n(UINT32_MAX); });
    case 7:
      return Envelope([&](wire::Envelope& e) {
        e.mutable_control_request()->set_command(wire::ControlRequest::BEST);
        e.mutable_control_request()->set_run(std::string(24, '9'));
      });
    default:
      // A session without a name that asks for everything.
      return Envelope([](wire::Envelope& e) { e.mutable_hello()->set_credit(UINT32_MAX); });
  }
}

TEST(SoakIT, HostileCrowdBesideOneHonestWorker) {
  const fs::path dir = fs::temp_directory_path() / ("simloid_soak_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string setup = (dir / "setup.pbtxt").string();
  std::ofstream(setup) << kSetup;

  // Undisturbed.
  const std::string ref_db = (dir / "ref.db").string();
  const Output ref = RunCommand({kBin + "/evo-master", "--db", ref_db, "--setup", setup, "--bind",
                                 "tcp://127.0.0.1:0", "--local-workers", "1", "--exit-when-done"},
                                (dir / "ref").string(), 120s);
  ASSERT_EQ(ref.code, 0) << ref.err;

  // Disturbed: the honest worker is slowed a little so the crowd meets every generation.
  const std::string db = (dir / "soak.db").string(), endpoint_file = (dir / "endpoint").string();
  Process master({kBin + "/evo-master", "--db", db, "--setup", setup, "--bind", "tcp://127.0.0.1:0",
                  "--endpoint-file", endpoint_file, "--exit-when-done"},
                 (dir / "master").string());
  const std::string endpoint = WaitForEndpoint(endpoint_file, master);
  ASSERT_FALSE(endpoint.empty()) << master.Stderr();
  std::this_thread::sleep_for(300ms);
  const long rss_before = RssKb(master.pid());
  Process honest({kBin + "/evo-worker", "--master", endpoint, "--jobs", "1", "--name", "honest",
                  "--test-episode-delay-ms", "20"},
                 (dir / "honest").string());

  zmq::context_t ctx(1);
  ctx.set(zmq::ctxopt::max_sockets, 4096);
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  int sent = 0;
  // Batches of 50 open connections at a time, each sending one adversarial message and, for
  // results, a second with the next generation; closed without waiting (linger 100 ms).
  for (int batch = 0; sent < kHostileConnections && std::chrono::steady_clock::now() < deadline;
       ++batch) {
    std::vector<zmq::socket_t> sockets;
    for (int k = 0; k < 50 && sent < kHostileConnections; ++k, ++sent) {
      sockets.emplace_back(ctx, zmq::socket_type::dealer);
      zmq::socket_t& s = sockets.back();
      s.set(zmq::sockopt::linger, 100);
      s.set(zmq::sockopt::sndhwm, 10);
      s.connect(endpoint);
      for (uint64_t g : {uint64_t(batch % 10), uint64_t(batch % 10 + 1)})
        s.send(zmq::buffer(Hostile(sent, g)), zmq::send_flags::dontwait);
    }
    // Hostile sessions that said Hello hold leases for a while: answer each Work they got
    // with a NaN, and then disappear.
    for (int turn = 0; turn < 3; ++turn) {
      for (zmq::socket_t& s : sockets) {
        zmq::message_t m;
        while (s.recv(m, zmq::recv_flags::dontwait)) {
          wire::Envelope e;
          if (!e.ParseFromArray(m.data(), static_cast<int>(m.size())) || !e.has_work()) continue;
          const wire::ItemKey key = e.work().key();
          s.send(zmq::buffer(Envelope([&](wire::Envelope& r) {
                   *r.mutable_result()->mutable_key() = key;
                   r.mutable_result()->set_fitness(std::numeric_limits<double>::quiet_NaN());
                   r.mutable_result()->set_credit(UINT32_MAX);
                 })),
                 zmq::send_flags::dontwait);
        }
      }
      std::this_thread::sleep_for(5ms);
    }
    if (!master.Running()) break;
  }
  EXPECT_EQ(sent, kHostileConnections);
  ASSERT_TRUE(master.Running()) << master.Stderr();
  const long rss_after = RssKb(master.pid());

  const auto code = master.Wait(180s);
  ASSERT_TRUE(code.has_value()) << "the run stalled\n" << master.Stderr().substr(0, 4000);
  EXPECT_EQ(*code, 0) << master.Stderr().substr(0, 4000);
  honest.Signal(SIGTERM);
  honest.Wait(20s);

  EXPECT_EQ(Best(dir, db, "best"), Best(dir, ref_db, "ref_best"));
  EXPECT_EQ(History(dir, db, "history"), History(dir, ref_db, "ref_history"));
  auto store = store::Store::Open(db, store::Store::Mode::kReadOnly);
  ASSERT_TRUE(store.ok()) << store.error().message;
  auto run = (*store)->FindRun("soak-it");
  ASSERT_TRUE(run.ok());
  auto events = (*store)->Events(run->id);
  ASSERT_TRUE(events.ok());
  for (const auto& e : *events) EXPECT_NE(e.kind, "nondeterminism") << e.detail;
  auto workers = (*store)->Workers();
  ASSERT_TRUE(workers.ok());
  EXPECT_LE(workers->size(), 2u) << "a row per hostile connection";
  EXPECT_GT(rss_before, 0);
  EXPECT_LT(rss_after - rss_before, kMaxRssGrowthKb)
      << "master RSS " << rss_before << " kB -> " << rss_after << " kB";
  // Bad input is logged, but not a line per message.
  const std::string log = master.Stderr();
  EXPECT_LT(std::count(log.begin(), log.end(), '\n'), 600) << log.substr(0, 4000);
  std::printf("soak: master RSS %ld kB -> %ld kB over %d hostile connections\n", rss_before,
              rss_after, sent);
}

}  // namespace
}  // namespace simloid::testing
