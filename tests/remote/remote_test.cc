// evo-worker serve over real sockets on 127.0.0.1: controllers driven through the socket reach
// eval's fitness bit for bit, seeds repeat, and every kind of bad input gets its one-line error
// (or a close) while the server and the other sessions go on.
#include <cstring>
#include <thread>

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "common/genome_file.h"
#include "common/json_io.h"
#include "common/seeds.h"
#include "common/setup_loader.h"
#include "tests/integration/process.h"
#include "tests/remote/controller_client.h"
#include "tests/scratch_dir.h"
#include "worker/episode/episode.h"
#include "worker/remote/remote_session.h"
#include "worker/remote/tcp_server.h"

namespace simloid {
namespace {

using testing::DriveEpisode;
using testing::Fields;
using testing::LineClient;
using testing::Number;

Setup Load(const std::string& file, std::vector<std::string> overrides = {}) {
  auto s =
      LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/" + file, std::move(overrides)});
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.ok() ? *s : Setup();
}

std::vector<double> ShippedGait() {
  auto g = ReadGenomeFile(std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/forward-sine-n2.genome");
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
  return g.ok() ? *g : std::vector<double>();
}

std::vector<double> BusyGenome(const Setup& setup) {
  auto layout = GenomeLayoutForSetup(setup);
  EXPECT_TRUE(layout.ok());
  std::vector<double> g(layout.ok() ? layout->size() : 0);
  for (size_t i = 0; i < g.size(); ++i) g[i] = 0.15 * std::sin(1.7 * static_cast<double>(i) + 0.3);
  return g;
}

uint64_t Bits(double d) {
  uint64_t u;
  std::memcpy(&u, &d, sizeof(u));
  return u;
}

std::vector<std::string> ServoNames(const Setup& setup) {
  auto names = ServoNamesForSetup(setup);
  EXPECT_TRUE(names.ok());
  return names.ok() ? *names : std::vector<std::string>();
}

// A server on 127.0.0.1:<free port> running on its own thread for the test's lifetime.
class Server {
 public:
  explicit Server(const Setup& setup, remote::ServerOptions options = {}) {
    spdlog::set_level(spdlog::level::warn);
    options.listen = "127.0.0.1:0";
    auto s = remote::TcpServer::Create(setup, options);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    if (!s.ok()) return;
    server_ = std::move(*s);
    thread_ = std::thread([this] { status_ = server_->Run(); });
  }
  ~Server() {
    if (server_) server_->Stop();
    if (thread_.joinable()) thread_.join();
    EXPECT_TRUE(status_.ok());
  }
  int port() const { return server_ ? server_->port() : 0; }
  int sessions() const { return server_->sessions(); }

  // A connected client that has read its greeting.
  std::unique_ptr<LineClient> Connect() {
    auto c = std::make_unique<LineClient>(port());
    EXPECT_TRUE(c->connected());
    auto greeting = c->ReadLine();
    EXPECT_TRUE(greeting && greeting->rfind("simloid-tcp 1 ", 0) == 0)
        << greeting.value_or("<none>");
    return c;
  }

 private:
  std::unique_ptr<remote::TcpServer> server_;
  std::thread thread_;
  Status status_;
};

// Same fitness as RunEpisode (what `evo-worker eval` runs) for a controller driven through the
// socket.
void ExpectSameAsEval(LineClient& client, const Setup& setup, const std::vector<double>& genome,
                      uint64_t seed) {
  auto eval = RunEpisode(setup, genome, seed);
  ASSERT_TRUE(eval.ok()) << eval.error().message;
  auto names = ServoNames(setup);
  auto driven = DriveEpisode(client, setup, names, genome, "reset " + std::to_string(seed));
  ASSERT_TRUE(driven.failure.empty()) << driven.failure;
  auto f = Fields(driven.final_line);
  EXPECT_EQ(Bits(Number(f["fitness"])), Bits(eval->fitness))
      << "socket " << f["fitness"] << " vs eval " << eval->fitness;
  EXPECT_EQ(f["state"], eval->aborted ? "aborted" : "done");
  if (eval->aborted) {
    EXPECT_EQ(f["reason"], eval->abort_reason);
  }
  // The fitness query agrees with the last sense line.
  auto q = Fields(client.Ask("fitness"));
  EXPECT_EQ(q["fitness"], f["fitness"]);
}

TEST(RemoteTest, ShippedSineGaitThroughTheSocketReachesEvalsFitnessBitForBit) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=4"});
  Server server(setup);
  auto client = server.Connect();
  ExpectSameAsEval(*client, setup, ShippedGait(), 2006);
}

TEST(RemoteTest, SineAtTenMillisecondStepsMatchesEval) {
  simloid::Setup setup =
      Load("a1-sine-n2.pbtxt", {"task.episode_seconds=3", "simulation.step_seconds=0.01"});
  Server server(setup);
  auto client = server.Connect();
  ExpectSameAsEval(*client, setup, BusyGenome(setup), 5);
}

// The neural controller reads the foot contacts and updates at 20 Hz (every 5th step): the
// socket's sensors and schedule are the in-process ones.
TEST(RemoteTest, NeuralControllerWithSensorsMatchesEval) {
  simloid::Setup setup = Load("a3-neural.pbtxt", {"task.episode_seconds=3"});
  Server server(setup);
  auto client = server.Connect();
  EXPECT_EQ(client->Ask("sensors pos,acc,feet"), "ok sensors=pos,acc,feet");
  EXPECT_EQ(client->Ask("period 0.05"), "ok period=0.05 from_next_reset");
  ExpectSameAsEval(*client, setup, BusyGenome(setup), 3);
}

// QuickStep draws from ODE's global generator: two sessions stepping in turn must each still
// follow their own seed.
TEST(RemoteTest, InterleavedQuickStepSessionsEachMatchEval) {
  simloid::Setup setup = Load(
      "a1-sine-n2.pbtxt",
      {"task.episode_seconds=2", "simulation.solver=QUICKSTEP", "simulation.solver_iterations=20"});
  const auto genome = BusyGenome(setup);
  auto names = ServoNames(setup);
  Server server(setup);
  auto a = server.Connect();
  auto b = server.Connect();
  auto eval_a = RunEpisode(setup, genome, 1);
  auto eval_b = RunEpisode(setup, genome, 2);
  ASSERT_TRUE(eval_a.ok() && eval_b.ok());
  // Both clients compute the same targets at the same times; only their seeds differ.
  auto controller = CreateController(setup, names, genome);
  ASSERT_TRUE(controller.ok());
  std::string la = a->Ask("reset 1"), lb = b->Ask("reset 2");
  std::vector<double> targets(names.size());
  for (int guard = 0; guard < 100000; ++guard) {
    auto fa = Fields(la), fb = Fields(lb);
    const bool over_a = fa["state"] == "done" || fa["state"] == "aborted";
    const bool over_b = fb["state"] == "done" || fb["state"] == "aborted";
    if (over_a && over_b) {
      EXPECT_EQ(Bits(Number(fa["fitness"])), Bits(eval_a->fitness));
      EXPECT_EQ(Bits(Number(fb["fitness"])), Bits(eval_b->fitness));
      return;
    }
    for (auto [client, line, over] :
         {std::tuple{a.get(), &la, over_a}, std::tuple{b.get(), &lb, over_b}}) {
      if (over) continue;
      ControllerInputs in;
      in.time = Number(Fields(*line)["t"]);
      (*controller)->Compute(in, targets);
      std::string cmd = "targets";
      for (double v : targets) cmd += " " + testing::Text(v);
      ASSERT_EQ(client->Ask(cmd).substr(0, 2), "ok");
      *line = client->Ask("done");
    }
  }
  FAIL() << "episodes did not end";
}

TEST(RemoteTest, ResetWithASeedRepeatsBitForBitAndSeedsPickTheWorld) {
  // A rough floor laid out from the episode seed (rough_seed 0): the seed is visible.
  simloid::Setup setup = Load("robust-rough-n2.pbtxt", {"task.episode_seconds=2"});
  Server server(setup);
  auto client = server.Connect();
  ASSERT_EQ(client->Ask("privileged on").substr(0, 2), "ok");
  ASSERT_EQ(client->Ask("sensors pos,speed,load,acc,feet,angle,hip,heading,gyro"),
            "ok sensors=pos,speed,load,acc,feet,angle,hip,heading,gyro");
  auto names = ServoNames(setup);
  const auto genome = ShippedGait();
  auto first = DriveEpisode(*client, setup, names, genome, "reset 41", true);
  auto again = DriveEpisode(*client, setup, names, genome, "reset 41", true);
  auto other = DriveEpisode(*client, setup, names, genome, "reset 42", true);
  ASSERT_TRUE(first.failure.empty() && again.failure.empty() && other.failure.empty());
  EXPECT_EQ(first.lines, again.lines);
  EXPECT_NE(first.lines, other.lines);
  // The robot starts facing world x, so the gyro's integral follows the true yaw, apart by the
  // world's drawn gyro bias and noise and by the pelvis's tilt on the rough floor.
  auto last = Fields(first.final_line);
  ASSERT_TRUE(last.count("gyro") && last.count("heading")) << first.final_line;
  EXPECT_NEAR(Number(last["gyro"]), Number(last["heading"]), 0.1) << first.final_line;
  EXPECT_GT(std::abs(Number(last["heading"])), 0.2) << "a turn for the comparison to see";
  auto eval = RunEpisode(setup, genome, 41);
  ASSERT_TRUE(eval.ok());
  EXPECT_EQ(Bits(Number(Fields(first.final_line)["fitness"])), Bits(eval->fitness));
}

TEST(RemoteTest, ResetWithoutASeedPlaysEvalsDefaultEpisode) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=1"});
  Server server(setup);
  auto client = server.Connect();
  auto names = ServoNames(setup);
  const auto genome = ShippedGait();
  auto driven = DriveEpisode(*client, setup, names, genome, "reset");
  ASSERT_TRUE(driven.failure.empty()) << driven.failure;
  auto eval = RunEpisode(setup, genome, EpisodeSeed(setup.seed(), false, 0));
  ASSERT_TRUE(eval.ok());
  EXPECT_EQ(Bits(Number(Fields(driven.final_line)["fitness"])), Bits(eval->fitness));
}

TEST(RemoteTest, ProtocolShape) {
  // The protocol's shape, not the physics: with half the torque and zero goals the AX12 robot
  // falls before t = 1 (the episode ends `aborted`), so the ideal servo keeps the run to its end.
  simloid::Setup setup = Load(
      "a1-sine-n2.pbtxt", {"task.episode_seconds=1", "task.init_seconds=0.1", "servo.model=IDEAL"});
  Server server(setup);
  LineClient client(server.port());
  auto greeting = client.ReadLine();
  ASSERT_TRUE(greeting);
  EXPECT_EQ(
      *greeting,
      "simloid-tcp 1 setup=a1-sine-n2 servos=19 accels=16 step=0.02 period=0.02 sensors=pos,acc");
  auto info = Fields(client.Ask("info"));
  EXPECT_EQ(info["servos"], "19");
  EXPECT_EQ(testing::Numbers(info["lower"]).size(), 19u);
  EXPECT_EQ(client.Ask("setup").rfind("setup {\"name\":\"a1-sine-n2\"", 0), 0u);
  EXPECT_EQ(client.Ask("fitness"), "fitness t=0 state=none fitness=0");
  auto start = Fields(client.Ask("reset 3"));
  EXPECT_EQ(start["state"], "start");
  EXPECT_EQ(start["t"], "0");
  EXPECT_EQ(testing::Numbers(start["pos"]).size(), 19u);
  EXPECT_EQ(testing::Numbers(start["acc"]).size(), 16u);
  // The init phase (5 steps) runs without the client: the next decision is t = 0 again.
  auto run = Fields(client.Ask("done"));
  EXPECT_EQ(run["state"], "run");
  EXPECT_EQ(run["t"], "0");
  EXPECT_EQ(Fields(client.Ask("done"))["t"], "0.02");
  // Registers as the AX-12 has them, by index, name or all.
  EXPECT_EQ(client.Ask("torque all 1023 512"), "ok");
  EXPECT_EQ(client.Ask("torque r_knee 1023 1023"), "ok");
  EXPECT_EQ(client.Ask("speed 0 100"), "ok");
  EXPECT_EQ(
      client.Ask(
          "goals 512 512 512 512 512 512 512 512 512 512 512 512 512 512 512 512 512 512 512"),
      "ok");
  std::string line;
  for (int i = 0; i < 100 && Fields(line)["state"] != "done"; ++i) line = client.Ask("done");
  EXPECT_EQ(Fields(line)["state"], "done");
  EXPECT_EQ(Fields(line)["t"], "1");
  EXPECT_EQ(client.Ask("done").rfind("error done: episode over", 0), 0u);
  EXPECT_EQ(client.Ask("targets 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0")
                .rfind("error targets: episode over", 0),
            0u);
  EXPECT_EQ(Fields(client.Ask("reset"))["state"], "start");
  EXPECT_EQ(client.Ask("quit"), "bye");
  EXPECT_TRUE(client.AtEof());
}

std::string Zeros(int n, const std::string& last = "0") {
  std::string s;
  for (int i = 0; i < n - 1; ++i) s += " 0";
  return s + " " + last;
}

TEST(RemoteTest, EveryBadInputGetsOneErrorLineAndTheSessionGoesOn) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=1"});
  Server server(setup);
  auto client = server.Connect();
  struct Case {
    std::string line;
    std::string reply_prefix;
  };
  const std::vector<Case> before_reset = {
      {"done", "error done: no episode: send reset first"},
      {"targets" + Zeros(19), "error targets: no episode"},
      {"torque 0 1 1", "error torque: no episode"},
  };
  for (const auto& c : before_reset)
    EXPECT_EQ(client->Ask(c.line).rfind(c.reply_prefix, 0), 0u) << c.line;
  ASSERT_EQ(Fields(client->Ask("reset 1"))["state"], "start");
  const std::vector<Case> cases = {
      {"frobnicate 1 2", "error unknown command \"frobnicate\" (commands: help info"},
      {"", "error empty line"},
      {"\x01\x02\xff", "error unknown command \"???\""},
      {"TARGETS" + Zeros(19), "error unknown command \"TARGETS\""},
      {"targets 1 2 3",
       "error targets: expected 19 values (one per servo), got 3; nothing changed"},
      {"targets" + Zeros(20), "error targets: expected 19 values (one per servo), got 20"},
      {"targets" + Zeros(19, "abc"),
       "error targets: value 18 \"abc\" is not a number; nothing changed"},
      {"targets" + Zeros(19, "1.5x"), "error targets: value 18 \"1.5x\" is not a number"},
      {"targets" + Zeros(19, "nan"),
       "error targets: value 18 \"nan\" is not finite; nothing changed"},
      {"targets" + Zeros(19, "-inf"), "error targets: value 18 \"-inf\" is not finite"},
      {"targets" + Zeros(19, "1e999"), "error targets: value 18 \"1e999\" is not finite"},
      {"targets" + Zeros(19, "0x"), "error targets: value 18 \"0x\" is not a number"},
      {"targets" + Zeros(19, "100"), "ok clipped=1"},
      {"goals" + Zeros(19, "1024"),
       "error goals: value 18 \"1024\" is not an AX-12 goal position (an integer 0..1023)"},
      {"goals" + Zeros(19, "-1"), "error goals: value 18 \"-1\" is not an AX-12 goal position"},
      {"goals" + Zeros(19, "5.5"), "error goals: value 18 \"5.5\" is not an AX-12 goal position"},
      {"torque 19 10 10",
       "error torque: unknown servo \"19\" (an index 0..18, a name as in info, or all)"},
      {"torque l_nose 10 10", "error torque: unknown servo \"l_nose\""},
      {"torque 0 1024 10",
       "error torque: value \"1024\" is not an AX-12 register value (an integer 0..1023); nothing "
       "changed"},
      {"torque 0 10", "error torque: expected torque <servo|all> <max_torque> <torque_limit>"},
      {"speed all -1", "error speed: value \"-1\" is not an AX-12 register value"},
      {"speed all", "error speed: expected speed <servo|all> <units>"},
      {"reset -5", "error reset: episode seed \"-5\" is not an unsigned 64-bit integer"},
      {"reset 18446744073709551616",
       "error reset: episode seed \"18446744073709551616\" is not an unsigned"},
      {"reset 1 2", "error reset: expected reset [episode_seed]"},
      {"period 0.013", "error period: \"0.013\" s is not a multiple of the physics step"},
      {"period 0", "error period: expected period <seconds>"},
      {"period nan", "error period: expected period <seconds>"},
      {"period -0.02", "error period: expected period <seconds>"},
      {"sensors hip",
       "error sensors: hip is privileged (the real robot cannot measure it): send privileged on "
       "first"},
      {"sensors pos,bogus",
       "error sensors: unknown sensor \"bogus\" (known: "
       "pos,speed,load,acc,feet,angle,hip,heading,gyro)"},
      {"privileged maybe", "error privileged: expected privileged on|off"},
      {"done now", "error done: takes no arguments"},
      {"fitness please", "error fitness: takes no arguments"},
  };
  for (const auto& c : cases) {
    const std::string reply = client->Ask(c.line);
    EXPECT_EQ(reply.rfind(c.reply_prefix, 0), 0u) << "sent: " << c.line << "\ngot:  " << reply;
  }
  // Periods shorter than the 100 Hz bus need the privileged switch; at 0.02 s steps none
  // exists, so the check is made at 0.01 s steps below.
  EXPECT_EQ(Fields(client->Ask("done"))["state"], "run");
  EXPECT_EQ(client->Ask("quit"), "bye");

  simloid::Setup fine =
      Load("a1-sine-n2.pbtxt", {"task.episode_seconds=1", "simulation.step_seconds=0.005"});
  Server fine_server(fine);
  auto c2 = fine_server.Connect();
  EXPECT_EQ(c2->Ask("period").rfind("ok period=0.01", 0), 0u);
  EXPECT_EQ(c2->Ask("period 0.005")
                .rfind("error period: \"0.005\" s is faster than the robot's servo bus", 0),
            0u);
  EXPECT_EQ(c2->Ask("privileged on"), "ok privileged=1 sensors=pos,acc period=0.01");
  EXPECT_EQ(c2->Ask("period 0.005"), "ok period=0.005 from_next_reset");
  EXPECT_EQ(c2->Ask("sensors hip"), "ok sensors=hip");
  EXPECT_EQ(c2->Ask("privileged off"), "ok privileged=0 sensors=none period=0.01");
}

// A refused command changes nothing: a session that also sent refused lines steps exactly like
// one that did not.
TEST(RemoteTest, RefusedCommandsChangeNothing) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=1"});
  Server server(setup);
  auto clean = server.Connect();
  auto noisy = server.Connect();
  for (auto* c : {clean.get(), noisy.get()}) {
    ASSERT_EQ(c->Ask("privileged on").substr(0, 2), "ok");
    ASSERT_EQ(c->Ask("sensors pos,angle,hip"), "ok sensors=pos,angle,hip");
    c->Ask("reset 9");
  }
  const std::string good = "targets" + Zeros(19, "0.3");
  std::string a, b;
  for (int i = 0; i < 30; ++i) {
    ASSERT_EQ(clean->Ask(good), "ok");
    a = clean->Ask("done");
    ASSERT_EQ(noisy->Ask(good), "ok");
    ASSERT_EQ(noisy->Ask("targets" + Zeros(19, "nan")).substr(0, 5), "error");
    ASSERT_EQ(noisy->Ask("goals" + Zeros(19, "2000")).substr(0, 5), "error");
    ASSERT_EQ(noisy->Ask("torque all 5000 0").substr(0, 5), "error");
    b = noisy->Ask("done");
    ASSERT_EQ(a, b) << "step " << i;
  }
}

TEST(RemoteTest, OverlongLineIsRefusedAndClosedOthersGoOn) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=1"});
  remote::ServerOptions options;
  options.max_line_bytes = 1024;
  Server server(setup, options);
  auto other = server.Connect();
  auto flood = server.Connect();
  EXPECT_TRUE(flood->Send(std::string(5000, 'x')));
  EXPECT_EQ(flood->ReadLine().value_or(""), "error line longer than 1024 bytes: closing");
  EXPECT_TRUE(flood->AtEof());
  auto names = ServoNames(setup);
  ExpectSameAsEval(*other, setup, ShippedGait(), 4);
}

TEST(RemoteTest, ClientThatVanishesMidEpisodeLeavesTheOthersRunning) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=2"});
  Server server(setup);
  auto steady = server.Connect();
  {
    auto gone = server.Connect();
    gone->Ask("reset 1");
    gone->Ask("done");
    gone->Ask("done");
    // Commands in flight and nobody to read the replies.
    gone->Send("targets" + Zeros(19, "0.2") + "\ndone\ndone\ndone\n");
  }
  {
    auto gone = server.Connect();
    gone->Ask("reset 2");
    gone->Send("targets 0 0");  // half a line, then gone
  }
  ExpectSameAsEval(*steady, setup, ShippedGait(), 7);
  for (int i = 0; i < 200 && server.sessions() != 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server.sessions(), 1);
}

TEST(RemoteTest, SilentClientIsClosedAfterTheIdleTimeoutBusyOneIsNot) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=6"});
  remote::ServerOptions options;
  options.idle_timeout = std::chrono::milliseconds(1000);
  Server server(setup, options);
  auto silent = server.Connect();
  auto busy = server.Connect();
  // The busy client's episode takes longer than the timeout; it never pauses that long.
  ExpectSameAsEval(*busy, setup, ShippedGait(), 8);
  EXPECT_EQ(silent->ReadLine().value_or(""), "error idle for 1 s: closing");
  EXPECT_TRUE(silent->AtEof());
  EXPECT_EQ(busy->Ask("fitness").rfind("fitness ", 0), 0u);
}

TEST(RemoteTest, HundredIdleConnectionsAreServedOrRefusedAndTheServerGoesOn) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=2"});
  remote::ServerOptions options;
  options.max_sessions = 64;
  Server server(setup, options);
  auto active = server.Connect();
  std::vector<std::unique_ptr<LineClient>> idle;
  int greeted = 0, refused = 0;
  for (int i = 0; i < 100; ++i) {
    idle.push_back(std::make_unique<LineClient>(server.port()));
    ASSERT_TRUE(idle.back()->connected());
    auto first = idle.back()->ReadLine().value_or("");
    if (first.rfind("simloid-tcp 1 ", 0) == 0) {
      ++greeted;
    } else {
      EXPECT_EQ(first, "error server full (64 sessions): try again later");
      EXPECT_TRUE(idle.back()->AtEof());
      ++refused;
    }
  }
  EXPECT_EQ(greeted, 63);
  EXPECT_EQ(refused, 37);
  ExpectSameAsEval(*active, setup, ShippedGait(), 10);
  idle.clear();
  for (int i = 0; i < 200 && server.sessions() != 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server.sessions(), 1);
  auto late = server.Connect();
  EXPECT_EQ(late->Ask("quit"), "bye");
}

TEST(RemoteTest, ServerRefusesSetupsAndAddressesItCannotServe) {
  simloid::Setup analytic = Load("a1-sine-n2.pbtxt", {"task.type=sphere"});
  remote::ServerOptions options;
  auto s = remote::TcpServer::Create(analytic, options);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("task.type: \"sphere\""), std::string::npos)
      << s.error().message;
  simloid::Setup setup = Load("a1-sine-n2.pbtxt");
  for (const char* bad : {"nonsense", "127.0.0.1:", "127.0.0.1:http", "999.1.1.1:7000"}) {
    options.listen = bad;
    auto r = remote::TcpServer::Create(setup, options);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().message.rfind("--listen \"" + std::string(bad) + "\"", 0), 0u)
        << r.error().message;
  }
}

// The real binaries: `evo-worker serve` driven through its socket reaches the fitness
// `evo-worker eval --json` prints, bit for bit.
TEST(RemoteTest, ServeBinaryMatchesEvalBinary) {
  using testing_support::ScratchPath;
  const std::string setup_path =
      std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/a1-sine-n2.pbtxt";
  const std::string genome_path =
      std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/forward-sine-n2.genome";
  auto eval = testing::RunCommand(
      {EVO_WORKER_PATH, "eval", "--setup", setup_path, "--set", "task.episode_seconds=3",
       "--genome", genome_path, "--episode-seed", "12", "--json"},
      ScratchPath("eval"));
  ASSERT_EQ(eval.code, 0) << eval.err;
  auto parsed = ParseJson(eval.out);
  ASSERT_TRUE(parsed.ok());
  const Json* fitness = Member(*parsed, "fitness");
  ASSERT_TRUE(fitness != nullptr && fitness->is_number()) << eval.out;
  const double eval_fitness = fitness->get<double>();

  testing::Process serve({EVO_WORKER_PATH, "serve", "--setup", setup_path, "--set",
                          "task.episode_seconds=3", "--listen", "127.0.0.1:0"},
                         ScratchPath("serve"));
  int port = 0;
  for (int i = 0; i < 3000 && port == 0; ++i) {
    const std::string out = serve.Stdout();
    const size_t at = out.find("listening on 127.0.0.1:");
    if (at != std::string::npos && out.find('\n', at) != std::string::npos) {
      port = std::atoi(out.c_str() + at + std::strlen("listening on 127.0.0.1:"));
    } else {
      ASSERT_TRUE(serve.Running()) << serve.Stderr();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ASSERT_GT(port, 0) << serve.Stderr();
  LineClient client(port);
  ASSERT_TRUE(client.ReadLine());
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=3"});
  auto names = ServoNames(setup);
  auto driven = DriveEpisode(client, setup, names, ShippedGait(), "reset 12");
  ASSERT_TRUE(driven.failure.empty()) << driven.failure;
  EXPECT_EQ(Bits(Number(Fields(driven.final_line)["fitness"])), Bits(eval_fitness));
  serve.Signal(SIGTERM);
  EXPECT_EQ(serve.Wait(std::chrono::seconds(20)), 0) << serve.Stderr();
}

TEST(RemoteTest, ServeCommandBadInputExitsTwo) {
  using testing_support::ScratchPath;
  const std::string setup_path =
      std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/a1-sine-n2.pbtxt";
  auto bad_listen =
      testing::RunCommand({EVO_WORKER_PATH, "serve", "--setup", setup_path, "--listen", "nowhere"},
                          ScratchPath("bad_listen"));
  EXPECT_EQ(bad_listen.code, 2);
  EXPECT_NE(bad_listen.err.find("--listen \"nowhere\": expected host:port"), std::string::npos)
      << bad_listen.err;
  auto bad_timeout =
      testing::RunCommand({EVO_WORKER_PATH, "serve", "--setup", setup_path, "--idle-timeout", "-1"},
                          ScratchPath("bad_timeout"));
  EXPECT_EQ(bad_timeout.code, 2);
  EXPECT_NE(bad_timeout.err.find("--idle-timeout"), std::string::npos) << bad_timeout.err;
}

}  // namespace
}  // namespace simloid
