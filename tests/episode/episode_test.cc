// Episodes: determinism bit for bit (in one process and across two), the init phase, and each
// abort rule triggered by a setup built to trigger it.
#include "worker/episode/episode.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>

#include "common/json.h"
#include "common/seeds.h"
#include "common/setup_loader.h"
#include "worker/controllers/controller_registry.h"

namespace simloid {
namespace {

Setup Load(const std::string& file, std::vector<std::string> overrides = {}) {
  std::string path = file.empty() ? "" : std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/" + file;
  auto s = LoadSetup({path, std::move(overrides)});
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.ok() ? *s : Setup();
}

std::vector<double> InitGenome(const Setup& setup) {
  auto layout = GenomeLayoutForSetup(setup);
  EXPECT_TRUE(layout.ok()) << (layout.ok() ? "" : layout.error().message);
  std::vector<double> g;
  if (layout.ok())
    for (const auto& gene : *layout) g.push_back(gene.init);
  return g;
}

// A walking-like genome: every amplitude and phase set, so the whole servo and contact model
// is exercised.
std::vector<double> BusyGenome(const Setup& setup) {
  std::vector<double> g = InitGenome(setup);
  for (size_t i = 0; i < g.size(); ++i) g[i] = 0.15 * std::sin(1.7 * static_cast<double>(i) + 0.3);
  return g;
}

uint64_t Bits(double d) {
  uint64_t u;
  std::memcpy(&u, &d, sizeof(u));
  return u;
}

TEST(EpisodeTest, SameInputsGiveBitIdenticalTraceAndFitness) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=3"});
  auto genome = BusyGenome(setup);
  std::ostringstream trace_a, trace_b;
  auto a = RunEpisode(setup, genome, 11, {&trace_a});
  auto b = RunEpisode(setup, genome, 11, {&trace_b});
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(Bits(a->fitness), Bits(b->fitness));
  EXPECT_EQ(a->steps, b->steps);
  EXPECT_EQ(trace_a.str(), trace_b.str());
  EXPECT_GT(a->steps, 100u);
}

TEST(EpisodeTest, QuickStepIsDeterministicAfterOtherEpisodes) {
  // QuickStep draws from ODE's global RNG: an episode in between must not change the result.
  simloid::Setup setup = Load("a1-sine-n1.pbtxt", {"task.episode_seconds=2", "simulation.solver=QUICKSTEP"});
  auto genome = BusyGenome(setup);
  auto a = RunEpisode(setup, genome, 5);
  auto other = RunEpisode(setup, genome, 6);
  auto b = RunEpisode(setup, genome, 5);
  ASSERT_TRUE(a.ok() && b.ok() && other.ok());
  EXPECT_EQ(Bits(a->fitness), Bits(b->fitness));
}

// `evo-worker eval --json ARGS` in a process of its own, its output parsed.
json::Value EvalInOtherProcess(const std::string& args) {
  const std::string cmd = std::string(EVO_WORKER_PATH) + " eval --json " + args;
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  if (!p) {
    ADD_FAILURE() << "cannot run " << cmd;
    return {};
  }
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p.get())) > 0) out.append(buf, n);
  auto parsed = json::Parse(out);
  if (!parsed.ok() || !parsed->find("fitness")) {
    ADD_FAILURE() << cmd << " printed: " << out;
    return json::Object{{"fitness", json::Value(-1.0)}, {"steps", json::Value(0)}};
  }
  return *parsed;
}

// QuickStep, whose constraint order follows the episode seed: eval's default seed must be the one
// a run's episodes get (generation 0's), and --episode-seed must reach the physics.
TEST(EpisodeTest, TwoProcessesAgreeBitForBit) {
  const std::vector<std::string> overrides = {"task.episode_seconds=2", "task.type=forward",
                                              "simulation.solver=QUICKSTEP",
                                              "simulation.solver_iterations=40"};
  std::string args = std::string("--setup ") + SIMLOID_SOURCE_DIR + "/deploy/setups/stand.pbtxt";
  for (const std::string& o : overrides) args += " --set " + o;
  json::Value a = EvalInOtherProcess(args), b = EvalInOtherProcess(args);
  // JSON numbers are written shortest-round-trip, so equal text means equal bits.
  EXPECT_EQ(Bits(a.find("fitness")->as_number()), Bits(b.find("fitness")->as_number()));
  EXPECT_EQ(a.find("steps")->as_number(), b.find("steps")->as_number());
  simloid::Setup setup = Load("stand.pbtxt", overrides);
  const uint64_t run_seed = EpisodeSeed(setup.seed(), false, 0);
  ASSERT_EQ(a.find("episode_seed")->as_string(), std::to_string(run_seed));
  auto here = RunEpisode(setup, {}, run_seed);
  ASSERT_TRUE(here.ok());
  EXPECT_EQ(Bits(here->fitness), Bits(a.find("fitness")->as_number()));

  json::Value seeded = EvalInOtherProcess(args + " --episode-seed 7");
  auto here7 = RunEpisode(setup, {}, 7);
  ASSERT_TRUE(here7.ok());
  EXPECT_EQ(Bits(here7->fitness), Bits(seeded.find("fitness")->as_number()));
}

// The README's gait command: the shipped Sine N2 genome walks at least 1 m in 10 s without
// falling or leaving the line, and the walk is the same bits here as in another process.
TEST(EpisodeTest, ShippedGaitWalksOneMetreInTenSeconds) {
  const std::string genome_path = std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/forward-sine-n2.genome";
  json::Value r = EvalInOtherProcess(std::string("--setup ") + SIMLOID_SOURCE_DIR +
                                     "/deploy/setups/a1-sine-n2.pbtxt --set task.episode_seconds=10"
                                     " --genome " + genome_path);
  ASSERT_TRUE(r.find("aborted") && r.find("abort_reason"));
  EXPECT_FALSE(r.find("aborted")->as_bool()) << r.find("abort_reason")->as_string();
  EXPECT_GE(r.find("fitness")->as_number(), 1.0);
  EXPECT_EQ(r.find("sim_seconds")->as_number(), 11.0);  // 1 s init + 10 s walking

  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=10"});
  auto genome = ReadGenomeForLayout(*GenomeLayoutForSetup(setup), "sine", genome_path);
  ASSERT_TRUE(genome.ok()) << genome.error().message;
  auto here = RunEpisode(setup, *genome, EpisodeSeed(setup.seed(), false, 0));
  ASSERT_TRUE(here.ok()) << here.error().message;
  EXPECT_EQ(Bits(here->fitness), Bits(r.find("fitness")->as_number()));
}

TEST(EpisodeTest, StandingPoseScoresTheWholeEpisode) {
  simloid::Setup setup = Load("stand.pbtxt", {"task.episode_seconds=5"});
  auto r = RunEpisode(setup, {}, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r->aborted) << r->abort_reason;
  EXPECT_NEAR(r->fitness, 5.0, 0.011);
  EXPECT_EQ(r->steps, 600u);  // 1 s init + 5 s at 0.01 s
}

TEST(EpisodeTest, DeepSquatCountsAsFall) {
  // Knees bent far with no init phase: the hip sinks more than task.fall_drop_m (0.10 m)
  // below where the controller phase began. (With an init phase the squat would be the start.)
  simloid::Setup setup = Load("stand.pbtxt", {"controller.pose.angles_rad.l_knee=1.8",
                                              "controller.pose.angles_rad.r_knee=1.8",
                                              "task.init_seconds=0"});
  auto r = RunEpisode(setup, {}, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->aborted);
  EXPECT_EQ(r->abort_reason, "fell");
  EXPECT_LT(r->fitness, 5.0);
}

// Both hips rolled the same way from the first step: the hip shifts sideways by more than the
// 2 cm this setup allows, without falling.
simloid::Setup LeanSideways(const std::string& task) {
  return Load("stand.pbtxt", {"task.type=" + task, "task.max_deviation_m=0.02",
                              "controller.pose.angles_rad.l_hip_roll=0.2",
                              "controller.pose.angles_rad.r_hip_roll=-0.2",
                              "controller.pose.angles_rad.l_ankle_roll=-0.2",
                              "controller.pose.angles_rad.r_ankle_roll=0.2",
                              "task.init_seconds=0", "task.fall_drop_m=1"});
}

TEST(EpisodeTest, LeaningOffTheWalkingLineAborts) {
  simloid::Setup setup = LeanSideways("forward");
  auto r = RunEpisode(setup, {}, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->aborted);
  EXPECT_EQ(r->abort_reason, "off_line");
  EXPECT_GT(r->steps, 1u);
}

TEST(EpisodeTest, LeavingTheCircleAborts) {
  simloid::Setup setup = LeanSideways("turn");
  auto r = RunEpisode(setup, {}, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->aborted);
  EXPECT_EQ(r->abort_reason, "left_circle");
  EXPECT_GT(r->steps, 1u);
}

TEST(EpisodeTest, WrongGenomeSizeIsAnError) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt");
  auto r = RunEpisode(setup, std::vector<double>(7, 0.0), 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("51"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace simloid
