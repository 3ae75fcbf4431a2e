// Episodes: determinism bit for bit (in one process and across two), the init phase, and each
// abort rule triggered by a setup built to trigger it.
#include "worker/episode/episode.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <numbers>
#include <span>
#include <sstream>

#include <gtest/gtest.h>

#include "common/json_io.h"
#include "common/seeds.h"
#include "common/setup_loader.h"
#include "worker/controllers/controller_registry.h"
#include "worker/episode/episode_runner.h"
#include "worker/sim/randomization.h"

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
  simloid::Setup setup =
      Load("a1-sine-n1.pbtxt", {"task.episode_seconds=2", "simulation.solver=QUICKSTEP"});
  auto genome = BusyGenome(setup);
  auto a = RunEpisode(setup, genome, 5);
  auto other = RunEpisode(setup, genome, 6);
  auto b = RunEpisode(setup, genome, 5);
  ASSERT_TRUE(a.ok() && b.ok() && other.ok());
  EXPECT_EQ(Bits(a->fitness), Bits(b->fitness));
}

// `evo-worker eval --json ARGS` in a process of its own, its output parsed.
Json EvalInOtherProcess(const std::string& args) {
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
  auto parsed = ParseJson(out);
  if (!parsed.ok() || !parsed->contains("fitness")) {
    ADD_FAILURE() << cmd << " printed: " << out;
    return Json{{"fitness", -1.0}, {"steps", 0}};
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
  Json a = EvalInOtherProcess(args), b = EvalInOtherProcess(args);
  // JSON numbers are written shortest-round-trip, so equal text means equal bits.
  EXPECT_EQ(Bits(a.at("fitness").get<double>()), Bits(b.at("fitness").get<double>()));
  EXPECT_EQ(a.at("steps").get<double>(), b.at("steps").get<double>());
  simloid::Setup setup = Load("stand.pbtxt", overrides);
  const uint64_t run_seed = EpisodeSeed(setup.seed(), false, 0);
  ASSERT_EQ(a.at("episode_seed").get<std::string>(), std::to_string(run_seed));
  auto here = RunEpisode(setup, {}, run_seed);
  ASSERT_TRUE(here.ok());
  EXPECT_EQ(Bits(here->fitness), Bits(a.at("fitness").get<double>()));

  Json seeded = EvalInOtherProcess(args + " --episode-seed 7");
  auto here7 = RunEpisode(setup, {}, 7);
  ASSERT_TRUE(here7.ok());
  EXPECT_EQ(Bits(here7->fitness), Bits(seeded.at("fitness").get<double>()));
}

// The README's gait command: the shipped Sine N2 genome walks at least 1 m in 10 s without
// falling or leaving the line, and the walk is the same bits here as in another process.
TEST(EpisodeTest, ShippedGaitWalksOneMetreInTenSeconds) {
  const std::string genome_path =
      std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/forward-sine-n2.genome";
  Json r = EvalInOtherProcess(std::string("--setup ") + SIMLOID_SOURCE_DIR +
                              "/deploy/setups/a1-sine-n2.pbtxt --set task.episode_seconds=10"
                              " --genome " +
                              genome_path);
  ASSERT_TRUE(r.contains("aborted") && r.contains("abort_reason"));
  EXPECT_FALSE(r.at("aborted").get<bool>()) << r.at("abort_reason").get<std::string>();
  EXPECT_GE(r.at("fitness").get<double>(), 1.0);
  EXPECT_EQ(r.at("sim_seconds").get<double>(), 11.0);  // 1 s init + 10 s walking

  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=10"});
  auto genome = ReadGenomeForLayout(*GenomeLayoutForSetup(setup), "sine", genome_path);
  ASSERT_TRUE(genome.ok()) << genome.error().message;
  auto here = RunEpisode(setup, *genome, EpisodeSeed(setup.seed(), false, 0));
  ASSERT_TRUE(here.ok()) << here.error().message;
  EXPECT_EQ(Bits(here->fitness), Bits(r.at("fitness").get<double>()));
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
  simloid::Setup setup =
      Load("stand.pbtxt", {"controller.pose.angles_rad.l_knee=1.8",
                           "controller.pose.angles_rad.r_knee=1.8", "task.init_seconds=0"});
  auto r = RunEpisode(setup, {}, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->aborted);
  EXPECT_EQ(r->abort_reason, "fell");
  EXPECT_LT(r->fitness, 5.0);
}

// Both hips rolled the same way from the first step: the hip shifts sideways by more than the
// 2 cm this setup allows, without falling.
simloid::Setup LeanSideways(const std::string& task) {
  return Load(
      "stand.pbtxt",
      {"task.type=" + task, "task.max_deviation_m=0.02",
       "controller.pose.angles_rad.l_hip_roll=0.2", "controller.pose.angles_rad.r_hip_roll=-0.2",
       "controller.pose.angles_rad.l_ankle_roll=-0.2",
       "controller.pose.angles_rad.r_ankle_roll=0.2", "task.init_seconds=0", "task.fall_drop_m=1"});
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

// --- issue 7: honest start, randomized worlds, robust fitness ------------------------------

// The robot rests on the floor at t = 0 and nothing kicks it: no joint faster than 1 rad/s in
// the first 0.1 s of stand, at either step size, and the soles sink less than 1 mm.
TEST(EpisodeTest, StartsRestingWithoutAKick) {
  for (const char* step : {"simulation.step_seconds=0.01", "simulation.step_seconds=0.02"}) {
    simloid::Setup setup =
        Load("stand.pbtxt", {step, "task.episode_seconds=1", "servo.model=AX12"});
    std::ostringstream trace;
    auto r = RunEpisode(setup, {}, 1, {&trace});
    ASSERT_TRUE(r.ok()) << r.error().message;
    std::istringstream in(trace.str());
    std::string header, line;
    std::getline(in, header);
    std::vector<std::string> names;
    for (size_t a = 0, b; a <= header.size(); a = b + 1) {
      b = header.find(',', a);
      if (b == std::string::npos) b = header.size();
      names.push_back(header.substr(a, b - a));
    }
    std::vector<double> prev;
    double prev_t = 0, fastest = 0;
    while (std::getline(in, line)) {
      std::vector<double> row;
      for (size_t a = 0, b; a <= line.size(); a = b + 1) {
        b = line.find(',', a);
        if (b == std::string::npos) b = line.size();
        row.push_back(std::strtod(line.substr(a, b - a).c_str(), nullptr));
      }
      if (row[0] > 0.1 + 1e-9) break;
      if (!prev.empty() && row[0] > prev_t) {
        for (size_t c = 0; c < names.size(); ++c)
          if (names[c].size() > 6 && names[c].substr(names[c].size() - 6) == ".angle")
            fastest = std::max(fastest, std::abs(row[c] - prev[c]) / (row[0] - prev_t));
      }
      prev = row;
      prev_t = row[0];
    }
    EXPECT_LT(fastest, 1.0) << step;
  }
  // Penetration: the lowest sole face at t = 0 and after the first steps.
  auto model = sim::LoadRobotModel(std::string(SIMLOID_SOURCE_DIR) + "/worker/models/bioloid.urdf");
  ASSERT_TRUE(model.ok());
  simloid::Setup setup = Load("stand.pbtxt", {"servo.model=AX12"});
  auto w = sim::World::Create(setup, *model, 1);
  ASSERT_TRUE(w.ok());
  for (int i = 0; i < 50; ++i) {
    // The feet midpoint is the soles' centre, 4.5 mm above their bottom face.
    EXPECT_GT((*w)->feet_midpoint().z() - 0.0045, -0.001) << "step " << i;
    (*w)->Step();
  }
}

// A limp robot (torque 0) collapses during the init phase; scored from t = 0, that is a fall.
TEST(EpisodeTest, LimpRobotFallsInStand) {
  simloid::Setup setup = Load("stand.pbtxt", {"task.episode_seconds=5", "servo.torque_register=0",
                                              "servo.model=AX12", "task.score_after_init=false"});
  auto r = RunEpisode(setup, {}, 1);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->aborted);
  EXPECT_EQ(r->abort_reason, "fell");
  EXPECT_LT(r->fitness, 1.0);
}

// Old results replay: IDEAL with the first scoring rules gives the shipped gait's 2006-model
// figure to the bit (measured before issue 7: 2.0078169688512664 m).
TEST(EpisodeTest, IdealServoReplaysOldResults) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=10", "servo.model=IDEAL",
                                                   "task.score_after_init=true"});
  const std::string genome_path =
      std::string(SIMLOID_SOURCE_DIR) + "/tests/episode/data/old-forward-sine-n2.genome";
  auto genome = ReadGenomeForLayout(*GenomeLayoutForSetup(setup), "sine", genome_path);
  ASSERT_TRUE(genome.ok()) << genome.error().message;
  auto r = RunEpisode(setup, *genome, EpisodeSeed(setup.seed(), false, 0));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->fitness, 2.0078169688512664);
}

// task.weight_aborted_by_time: an aborted episode keeps the share of its fitness that matches
// the share of the episode it lasted; an episode that runs to the end is not touched.
TEST(EpisodeTest, AbortedEpisodesWeightedByTheTimeTheyLasted) {
  auto run = [&](const std::string& genome_file, std::vector<std::string> sets) {
    simloid::Setup setup = Load("a1-sine-n2.pbtxt", sets);
    auto genome = ReadGenomeForLayout(*GenomeLayoutForSetup(setup), "sine",
                                      std::string(SIMLOID_SOURCE_DIR) + "/" + genome_file);
    EXPECT_TRUE(genome.ok()) << genome.error().message;
    auto r = RunEpisode(setup, *genome, EpisodeSeed(setup.seed(), false, 0));
    EXPECT_TRUE(r.ok()) << r.error().message;
    return *r;
  };
  // The shipped robust gait leaves the walking line after about 2 m (its header: 6.8 s).
  const std::string robust = "deploy/gaits/forward-sine-n2-robust.genome";
  const EpisodeResult plain = run(robust, {"task.episode_seconds=10"});
  const EpisodeResult weighted =
      run(robust, {"task.episode_seconds=10", "task.weight_aborted_by_time=true"});
  ASSERT_TRUE(plain.aborted) << "the gait no longer aborts: pick another genome for this test";
  ASSERT_GT(plain.fitness, 0);
  EXPECT_EQ(weighted.task_fitness, plain.task_fitness);
  EXPECT_EQ(weighted.steps, plain.steps);
  const double planned_steps =
      std::round(1.0 / 0.02) + std::round(10.0 / 0.02);  // a1-sine-n2: init 1 s, 0.02 s steps
  EXPECT_DOUBLE_EQ(weighted.fitness,
                   plain.fitness * static_cast<double>(plain.steps) / planned_steps);
  EXPECT_LT(weighted.fitness, plain.fitness);

  // Under the ideal servo the 2006 gait walks the whole 2 s: the same bits with the flag.
  const std::string old = "tests/episode/data/old-forward-sine-n2.genome";
  const EpisodeResult whole =
      run(old, {"task.episode_seconds=2", "servo.model=IDEAL", "task.score_after_init=true"});
  const EpisodeResult whole_weighted =
      run(old, {"task.episode_seconds=2", "servo.model=IDEAL", "task.score_after_init=true",
                "task.weight_aborted_by_time=true"});
  ASSERT_FALSE(whole.aborted) << whole.abort_reason;
  EXPECT_EQ(whole_weighted.fitness, whole.fitness);

  // A negative score is left alone: ending sooner must not make it better.
  const EpisodeResult backwards = run(old, {"task.episode_seconds=10"});
  const EpisodeResult backwards_weighted =
      run(old, {"task.episode_seconds=10", "task.weight_aborted_by_time=true"});
  ASSERT_TRUE(backwards.aborted);
  ASSERT_LT(backwards.fitness, 0);
  EXPECT_EQ(backwards_weighted.fitness, backwards.fitness);
}

struct ShippedGait {
  const char* setup;
  const char* genome;
  double fitness;
  std::vector<std::string> overrides = {};
};

// Plays each gait in the fixed world of its setup (plus `more` overrides) and expects its
// fitness to the bit, without an abort.
void ExpectShippedGaitsReplay(std::span<const ShippedGait> gaits,
                              const std::vector<std::string>& more = {}) {
  for (const ShippedGait& g : gaits) {
    std::vector<std::string> overrides = g.overrides;
    overrides.insert(overrides.end(), more.begin(), more.end());
    simloid::Setup setup = Load(g.setup, overrides);
    auto genome =
        ReadGenomeForSetup(setup, std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/" + g.genome);
    ASSERT_TRUE(genome.ok()) << genome.error().message;
    auto r = RunEpisode(setup, *genome, EpisodeSeed(setup.seed(), false, 0));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->aborted) << g.genome << ": " << r->abort_reason;
    EXPECT_EQ(r->fitness, g.fitness) << g.genome;
  }
}

// The evolved gaits in deploy/gaits/ replay the figures their headers record, to the bit: a
// change in the physics, the servo model or the controller shows up here, not in a user's lab.
TEST(EpisodeTest, ShippedEvolvedGaitsReplayTheirHeaders) {
  const ShippedGait shipped[] = {
      {"cma-sideways-neural.pbtxt", "sideways-neural.genome", 0.14427473318037043},
      {"demo.pbtxt", "forward-sine-n2-demo.genome", 1.4640601478667024},  // score_init_phase
      {"cma-turn-sine.pbtxt", "turn-sine.genome", 1898.8057604445871},
      {"a1-sine-n2.pbtxt",
       "forward-sine-n2-suite.genome",
       1.5004830331815588,
       {"task.episode_seconds=10", "controller.sine.half_period_mirror=true"}},
      {"a1-sine-n2.pbtxt",
       "forward-sine-n2-suite-k12.genome",
       1.4312212445285153,
       {"task.episode_seconds=10", "controller.sine.half_period_mirror=true"}},
      {"steer-sine-n2.pbtxt", "forward-sine-n2-steer.genome", 2.252227805052712},
      {"steer-sine-n2.pbtxt",
       "forward-sine-n2-steer-25s.genome",
       4.7915449553301181,
       {"task.episode_seconds=25"}},
      {"a3-neural-symmetric.pbtxt",
       "forward-neural.genome",
       0.60710425049203531,
       {"task.episode_seconds=10"}},
  };
  ExpectShippedGaitsReplay(shipped);
}

// The rule before scores began at the end of the init phase: task.score_init_phase true replays
// every shipped gait's figure from then to the bit (the figures their headers record), and the
// sideways gait's init-phase lurch is what the default rule takes away.
TEST(EpisodeTest, ScoreInitPhaseReplaysTheFiguresFromBeforeTheRule) {
  const ShippedGait old[] = {
      {"cma-sideways-neural.pbtxt", "sideways-neural.genome", 0.31765720805887648},
      {"cma-turn-sine.pbtxt", "turn-sine.genome", 1899.9153999001583},
      {"a1-sine-n2.pbtxt",
       "forward-sine-n2-suite.genome",
       1.4899243721906827,
       {"task.episode_seconds=10", "controller.sine.half_period_mirror=true"}},
      {"a1-sine-n2.pbtxt",
       "forward-sine-n2-suite-k12.genome",
       1.4373107675121397,
       {"task.episode_seconds=10", "controller.sine.half_period_mirror=true"}},
      {"steer-sine-n2.pbtxt", "forward-sine-n2-steer.genome", 2.2415923775695488},
      {"steer-sine-n2.pbtxt",
       "forward-sine-n2-steer-25s.genome",
       4.7873336813309209,
       {"task.episode_seconds=25"}},
      {"a3-neural-symmetric.pbtxt",
       "forward-neural.genome",
       0.60735830260586765,
       {"task.episode_seconds=10"}},
  };
  ExpectShippedGaitsReplay(old, {"task.score_init_phase=true"});
  // The lurch: of its 0.318 m the sideways gait made 0.173 m while blending into its start pose.
  simloid::Setup setup = Load("cma-sideways-neural.pbtxt");
  auto genome = ReadGenomeForSetup(
      setup, std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/sideways-neural.genome");
  ASSERT_TRUE(genome.ok());
  auto now = RunEpisode(setup, *genome, EpisodeSeed(setup.seed(), false, 0));
  ASSERT_TRUE(now.ok());
  EXPECT_NEAR(0.31765720805887648 - now->fitness, 0.173, 0.01);
}

// Under the default rule an episode that ends during the init phase scores 0, whatever the
// robot covered while blending; counted from t = 0 it keeps that distance.
TEST(EpisodeTest, AnAbortDuringTheInitPhaseScoresNothing) {
  // A 7 cm fall limit ends the sideways gait's crouching blend after 0.66 s of its 1 s.
  simloid::Setup setup = Load("cma-sideways-neural.pbtxt", {"task.fall_drop_m=0.07"});
  auto genome = ReadGenomeForSetup(
      setup, std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/sideways-neural.genome");
  ASSERT_TRUE(genome.ok());
  auto r = RunEpisode(setup, *genome, EpisodeSeed(setup.seed(), false, 0));
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r->aborted);
  ASSERT_LT(r->sim_seconds, setup.task().init_seconds());
  EXPECT_EQ(r->fitness, 0.0);
  setup.mutable_task()->set_score_init_phase(true);
  auto counted = RunEpisode(setup, *genome, EpisodeSeed(setup.seed(), false, 0));
  ASSERT_TRUE(counted.ok());
  EXPECT_GT(counted->fitness, 0.005);  // 7.6 mm to the right
}

simloid::Setup Randomized(std::vector<std::string> more = {}) {
  std::vector<std::string> o = {"task.episode_seconds=2", "servo.model=AX12"};
  o.insert(o.end(), more.begin(), more.end());
  simloid::Setup s = Load("a1-sine-n2.pbtxt", o);
  auto suite = LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/suites/standard.pbtxt", {}});
  EXPECT_TRUE(suite.ok());
  if (suite.ok()) *s.mutable_randomization() = suite->randomization();
  return s;
}

TEST(Randomization, DeterministicPerSeedAndVariesBetweenSeeds) {
  simloid::Setup setup = Randomized();
  auto genome = BusyGenome(setup);
  std::ostringstream ta, tb, tc;
  auto a = RunEpisode(setup, genome, 101, {&ta});
  auto b = RunEpisode(setup, genome, 101, {&tb});
  auto c = RunEpisode(setup, genome, 102, {&tc});
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(Bits(a->fitness), Bits(b->fitness));
  EXPECT_EQ(ta.str(), tb.str());
  EXPECT_NE(ta.str(), tc.str());
  // Every drawn quantity differs between two seeds.
  const int servos = 19, links = 28;
  sim::WorldDraw d1 = sim::DrawWorld(setup, 101, servos, links);
  sim::WorldDraw d2 = sim::DrawWorld(setup, 102, servos, links);
  sim::WorldDraw d1again = sim::DrawWorld(setup, 101, servos, links);
  EXPECT_EQ(d1.setup.SerializeAsString(), d1again.setup.SerializeAsString());
  EXPECT_EQ(d1.variation.stall_scale, d1again.variation.stall_scale);
  EXPECT_NE(d1.setup.servo().ax12().supply_voltage_v(), d2.setup.servo().ax12().supply_voltage_v());
  EXPECT_NE(d1.setup.simulation().floor().mu(), d2.setup.simulation().floor().mu());
  EXPECT_NE(d1.variation.stall_scale, d2.variation.stall_scale);
  EXPECT_NE(d1.variation.speed_scale, d2.variation.speed_scale);
  EXPECT_NE(d1.variation.backlash_rad, d2.variation.backlash_rad);
  EXPECT_NE(d1.variation.link_mass_scale, d2.variation.link_mass_scale);
  EXPECT_NE(d1.variation.initial_pose_offset_rad, d2.variation.initial_pose_offset_rad);
  EXPECT_NE(d1.noise.accelerometer_sigma, d2.noise.accelerometer_sigma);
  EXPECT_NE(d1.noise.seed, d2.noise.seed);
  for (double v : d1.variation.stall_scale) {
    EXPECT_GE(v, 0.85);
    EXPECT_LE(v, 1.05);
  }
  // Without a randomization section the world is the setup's.
  simloid::Setup fixed = Load("a1-sine-n2.pbtxt");
  sim::WorldDraw none = sim::DrawWorld(fixed, 101, servos, links);
  EXPECT_EQ(none.setup.SerializeAsString(), fixed.SerializeAsString());
  EXPECT_TRUE(none.variation.stall_scale.empty());
}

// randomization.sine_start_phase draws the sine controller's start per episode, from a stream of
// its own: adding it moves no other draw, and an episode with a drawn start plays exactly the
// fixed world's episode with that start_phase set by hand.
TEST(Randomization, SineStartPhaseIsDrawnPerEpisodeWithoutMovingOtherDraws) {
  simloid::Setup base = Randomized();
  simloid::Setup with = base;
  with.mutable_randomization()->mutable_sine_start_phase()->set_min(-0.05);
  with.mutable_randomization()->mutable_sine_start_phase()->set_max(0.05);
  const int servos = 19, links = 28;
  sim::WorldDraw a = sim::DrawWorld(with, 101, servos, links);
  sim::WorldDraw b = sim::DrawWorld(with, 102, servos, links);
  sim::WorldDraw plain = sim::DrawWorld(base, 101, servos, links);
  const double phase = a.setup.controller().sine().start_phase();
  EXPECT_GE(phase, -0.05);
  EXPECT_LE(phase, 0.05);
  EXPECT_NE(phase, b.setup.controller().sine().start_phase());
  EXPECT_EQ(plain.setup.controller().sine().start_phase(), 0.0);
  EXPECT_EQ(a.variation.stall_scale, plain.variation.stall_scale);
  EXPECT_EQ(a.setup.simulation().floor().mu(), plain.setup.simulation().floor().mu());
  EXPECT_EQ(a.noise.latency_steps, plain.noise.latency_steps);

  auto genome = BusyGenome(with);
  simloid::Setup by_hand = base;
  by_hand.mutable_controller()->mutable_sine()->set_start_phase(phase);
  auto drawn = RunEpisode(with, genome, 101);
  auto set = RunEpisode(by_hand, genome, 101);
  auto unshifted = RunEpisode(base, genome, 101);
  ASSERT_TRUE(drawn.ok() && set.ok() && unshifted.ok());
  EXPECT_EQ(Bits(drawn->fitness), Bits(set->fitness));
  EXPECT_NE(Bits(drawn->fitness), Bits(unshifted->fitness));
}

// The heading a steered controller reads (ControllerInputs::heading_rad) after every step of an
// episode, and the pelvis's yaw as the world has it.
struct HeadingTrace {
  std::vector<double> heading, yaw;
};
HeadingTrace TraceHeading(const simloid::Setup& setup, std::span<const double> genome,
                          uint64_t seed) {
  HeadingTrace out;
  auto runner = EpisodeRunner::Create(setup, genome, seed);
  EXPECT_TRUE(runner.ok()) << (runner.ok() ? "" : runner.error().message);
  if (!runner.ok()) return out;
  auto yaw = [&] {
    const Eigen::Matrix3d r = (*runner)->world().hip_rotation();
    return std::atan2(r(1, 0), r(0, 0));
  };
  out.yaw.push_back(yaw());
  while ((*runner)->Step()) {
    out.heading.push_back((*runner)->controller_inputs().heading_rad);
    out.yaw.push_back(yaw());
  }
  return out;
}

// The pelvis gyro, integrated from t = 0 (init phase included), follows the pelvis's turn. The
// turn gait is played as a steered gait with its steering at zero: it reads the gyro and moves
// exactly as the open-loop gait does, so the gyro's bias and noise move no physics bit.
TEST(Gyro, HeadingIsThePelvisTurnSinceTheStartPlusTheDrawnBias) {
  simloid::Setup open_loop = Load("cma-turn-sine.pbtxt", {"task.episode_seconds=3"});
  auto open_genome = ReadGenomeForSetup(
      open_loop, std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/turn-sine.genome");
  ASSERT_TRUE(open_genome.ok()) << open_genome.error().message;
  simloid::Setup fixed = open_loop;
  fixed.mutable_controller()->mutable_sine()->add_steer("l_hip_yaw");
  auto genome = LiftGenome(fixed, open_loop.controller().sine().harmonics(), *open_genome);
  ASSERT_TRUE(genome.ok()) << genome.error().message;
  ASSERT_EQ(genome->size(), open_genome->size() + 3);
  HeadingTrace exact = TraceHeading(fixed, *genome, 7);
  // An open-loop controller does not read the gyro, so the runner does not integrate it.
  HeadingTrace unread = TraceHeading(open_loop, *open_genome, 7);
  EXPECT_EQ(unread.yaw, exact.yaw);
  for (double h : unread.heading) ASSERT_EQ(h, 0.0);
  ASSERT_GT(exact.heading.size(), 100u);
  // The turn gait turns far, so unwrap the world yaw as the task does.
  double turn = 0;
  for (size_t i = 0; i < exact.heading.size(); ++i) {
    turn += std::remainder(exact.yaw[i + 1] - exact.yaw[i], 2 * std::numbers::pi);
    // A body-axis rate summed over 20 ms steps, not the world yaw's exact change: the robot
    // rocks, so the two part by a little, never by the turn.
    EXPECT_NEAR(exact.heading[i], turn, 0.03 + 0.05 * std::abs(turn)) << "step " << i;
  }
  EXPECT_GT(std::abs(turn), 0.5) << "the turn gait should turn the robot for this test to see";

  simloid::Setup biased = fixed;
  biased.mutable_randomization()->mutable_gyro_bias_rad_s()->set_min(0.01);
  biased.mutable_randomization()->mutable_gyro_bias_rad_s()->set_max(0.01);
  HeadingTrace drift = TraceHeading(biased, *genome, 7);
  ASSERT_EQ(drift.heading.size(), exact.heading.size());
  EXPECT_EQ(drift.yaw, exact.yaw);  // the physics did not notice
  for (size_t i = 0; i < drift.heading.size(); ++i)
    EXPECT_NEAR(drift.heading[i] - exact.heading[i], 0.01 * 0.02 * static_cast<double>(i + 1),
                1e-12);

  simloid::Setup noisy = fixed;
  noisy.mutable_randomization()->mutable_gyro_noise_rad_s()->set_min(0.005);
  noisy.mutable_randomization()->mutable_gyro_noise_rad_s()->set_max(0.005);
  HeadingTrace a = TraceHeading(noisy, *genome, 7), b = TraceHeading(noisy, *genome, 7);
  EXPECT_EQ(a.heading, b.heading);  // a function of the episode seed
  EXPECT_EQ(a.yaw, exact.yaw);
  EXPECT_NE(a.heading, exact.heading);
  auto result = RunEpisode(noisy, *genome, 7);
  auto plain = RunEpisode(open_loop, *open_genome, 7);
  ASSERT_TRUE(result.ok() && plain.ok());
  EXPECT_EQ(Bits(result->fitness), Bits(plain->fitness));
}

TEST(Gyro, BiasAndNoiseAreDrawnPerEpisodeFromStreamsOfTheirOwn) {
  simloid::Setup base = Randomized();
  ASSERT_TRUE(base.randomization().has_gyro_bias_rad_s()) << "the standard suite covers the gyro";
  const int servos = 19, links = 28;
  sim::WorldDraw a = sim::DrawWorld(base, 101, servos, links);
  sim::WorldDraw b = sim::DrawWorld(base, 102, servos, links);
  EXPECT_NE(a.noise.gyro_bias_rad_s, b.noise.gyro_bias_rad_s);
  EXPECT_NE(a.noise.gyro_sigma_rad_s, b.noise.gyro_sigma_rad_s);
  EXPECT_LE(std::abs(a.noise.gyro_bias_rad_s), 0.0087);
  simloid::Setup without = base;
  without.mutable_randomization()->clear_gyro_bias_rad_s();
  without.mutable_randomization()->clear_gyro_noise_rad_s();
  sim::WorldDraw c = sim::DrawWorld(without, 101, servos, links);
  EXPECT_EQ(c.noise.gyro_bias_rad_s, 0.0);
  EXPECT_EQ(c.variation.stall_scale, a.variation.stall_scale);
  EXPECT_EQ(c.noise.accelerometer_sigma, a.noise.accelerometer_sigma);
  c.setup.clear_randomization();
  a.setup.clear_randomization();
  EXPECT_EQ(c.setup.SerializeAsString(), a.setup.SerializeAsString());
}

// The error LoadSetup gives for a deploy setup with these overrides ("" when it loads).
std::string LoadError(const std::string& setup, std::vector<std::string> overrides) {
  auto s = LoadSetup(
      {std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/" + setup, std::move(overrides)});
  return s.ok() ? "" : s.error().message;
}

// It shifts the sine controller's pattern, so another controller, or a range beyond a cycle,
// is refused by name, also when the range comes from a suite file (which names no controller of
// its own, so its range is checked against the setup's).
TEST(Randomization, SineStartPhaseNeedsTheSineControllerAndARangeWithinACycle) {
  const std::vector<std::string> range = {"randomization.sine_start_phase.min=0",
                                          "randomization.sine_start_phase.max=0.1"};
  std::string e = LoadError("a3-neural.pbtxt", range);
  EXPECT_NE(e.find("randomization.sine_start_phase: expected controller.type \"sine\""),
            std::string::npos)
      << e;
  EXPECT_EQ(LoadError("a1-sine-n2.pbtxt", range), "");
  e = LoadError("a1-sine-n2.pbtxt",
                {"randomization.sine_start_phase.min=0", "randomization.sine_start_phase.max=1.5"});
  EXPECT_NE(e.find("within [-1, 1] cycles"), std::string::npos) << e;
  e = LoadError("a1-sine-n2.pbtxt", {"randomization.gyro_noise_rad_s.min=-0.1",
                                     "randomization.gyro_noise_rad_s.max=0.1"});
  EXPECT_NE(e.find("randomization.gyro_noise_rad_s.min"), std::string::npos) << e;
  EXPECT_NE(e.find("a standard deviation >= 0"), std::string::npos) << e;

  const std::string suite = ::testing::TempDir() + "/start-phase-suite.pbtxt";
  std::ofstream(suite) << "randomization { sine_start_phase { min: -0.05 max: 0.05 } }\n";
  auto sine = LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/a1-sine-n2.pbtxt",
                         {"randomization_suite=" + suite}});
  ASSERT_TRUE(sine.ok()) << sine.error().message;
  EXPECT_EQ(sine->randomization().sine_start_phase().max(), 0.05);
  e = LoadError("a3-neural.pbtxt", {"randomization_suite=" + suite});
  EXPECT_NE(e.find("ranges from randomization_suite " + suite +
                   ": randomization.sine_start_phase: expected controller.type"),
            std::string::npos)
      << e;
}

// Common random numbers: with evaluation.episodes K, every individual of a generation meets
// the same K worlds, and another generation (randomize_episodes) meets others.
TEST(RobustFitness, IndividualsOfAGenerationMeetTheSameWorlds) {
  simloid::Setup setup = Randomized(
      {"evaluation.episodes=3", "evaluation.aggregate=MIN", "evolution.randomize_episodes=true"});
  auto genome = BusyGenome(setup);
  const uint64_t gen4 = EpisodeSeed(setup.seed(), true, 4),
                 gen5 = EpisodeSeed(setup.seed(), true, 5);
  auto a = EvaluateGenome(setup, genome, gen4);
  auto b = EvaluateGenome(setup, genome, gen4);
  auto c = EvaluateGenome(setup, genome, gen5);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a->episodes.size(), 3u);
  std::vector<double> f;
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(Bits(a->episodes[k].fitness), Bits(b->episodes[k].fitness));
    // Episode k is the single episode at the k-th derived seed: the world follows the seed
    // only, so any individual given this generation's seed plays these worlds.
    auto single = RunEpisode(setup, genome, EvaluationEpisodeSeed(gen4, static_cast<uint32_t>(k)));
    ASSERT_TRUE(single.ok());
    EXPECT_EQ(Bits(single->fitness), Bits(a->episodes[k].fitness));
    f.push_back(a->episodes[k].fitness);
  }
  EXPECT_EQ(EvaluationEpisodeSeed(gen4, 0), gen4);
  EXPECT_NE(EvaluationEpisodeSeed(gen4, 1), EvaluationEpisodeSeed(gen5, 1));
  EXPECT_EQ(a->aggregate.fitness, *std::min_element(f.begin(), f.end()));
  EXPECT_NE(Bits(a->episodes[1].fitness), Bits(c->episodes[1].fitness));
  Evaluation e;
  e.set_aggregate(Evaluation::QUANTILE);
  e.set_quantile(0.5);
  EXPECT_EQ(AggregateFitness(e, {3, 1, 2}), 2.0);
  e.set_quantile(0.25);
  EXPECT_EQ(AggregateFitness(e, {4, 1, 2, 3, 5}), 2.0);
  e.set_aggregate(Evaluation::MEAN);
  EXPECT_EQ(AggregateFitness(e, {1, 2, 6}), 3.0);
}

Json RunJson(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  char buf[4096];
  size_t n;
  while (p && (n = fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  auto v = ParseJson(out);
  EXPECT_TRUE(v.ok()) << cmd << "\n" << out;
  return v.ok() ? *v : Json();
}

// Issue 7's goal, held by the steered gait: the standard suite's 20 worlds, >= 90 % without
// abort and median >= 1.5 m in 10 s. The figures are bits of this build, so the test is not a
// gamble; a change to the physics, the servo, the suite or the gyro that breaks the goal fails
// here and names the figures (the header records 95 % and 2.21 m).
TEST(Robustness, TheSteeredGaitMeetsIssue7sGoalOnTheStandardSuite) {
  const std::string src = SIMLOID_SOURCE_DIR;
  Json r = RunJson(std::string(EVO_WORKER_PATH) + " robustness --json --setup " + src +
                   "/deploy/setups/steer-sine-n2.pbtxt --genome " + src +
                   "/deploy/gaits/forward-sine-n2-steer.genome --trials 20 --suite " + src +
                   "/deploy/suites/standard.pbtxt");
  ASSERT_TRUE(r.contains("no_abort_fraction") && r.contains("q50"));
  EXPECT_GE(r.at("no_abort_fraction").get<double>(), 0.9);
  EXPECT_GE(r.at("q50").get<double>(), 1.5);
}

TEST(Robustness, JsonReportsQuantilesAndAborts) {
  const std::string src = SIMLOID_SOURCE_DIR;
  Json r = RunJson(std::string(EVO_WORKER_PATH) + " robustness --json --setup " + src +
                   "/deploy/setups/a1-sine-n2.pbtxt --set task.episode_seconds=1 --trials 3"
                   " --suite " +
                   src + "/deploy/suites/standard.pbtxt");
  for (const char* key : {"trials", "mean", "min", "max", "q10", "q50", "q90", "no_abort_fraction",
                          "aborts", "fitness", "abort_reasons", "build_id"})
    EXPECT_TRUE(r.contains(key)) << key;
  ASSERT_TRUE(r.contains("fitness"));
  EXPECT_EQ(r.at("fitness").size(), 3u);
  EXPECT_EQ(r.at("trials").get<double>(), 3);
  EXPECT_LE(r.at("min").get<double>(), r.at("q50").get<double>());
  // A bad suite is bad input.
  const std::string bad =
      std::string(EVO_WORKER_PATH) + " robustness --setup " + src +
      "/deploy/setups/a1-sine-n2.pbtxt --suite /no/such/suite.pbtxt > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
}

// --replay records the chosen trial, the same episode the report scored (issue 10).
TEST(Robustness, ReplaysTheChosenTrial) {
  const std::string src = SIMLOID_SOURCE_DIR;
  const std::string path = testing::TempDir() + "robustness-replay.json";
  std::remove(path.c_str());
  const std::string base = std::string(EVO_WORKER_PATH) + " robustness --setup " + src +
                           "/deploy/setups/a1-sine-n2.pbtxt --set task.episode_seconds=1 --trials 3"
                           " --suite " +
                           src + "/deploy/suites/standard.pbtxt --genome " + src +
                           "/deploy/gaits/forward-sine-n2.genome";
  Json r = RunJson(base + " --json --replay " + path + " --replay-trial 1");
  ASSERT_TRUE(r.contains("fitness"));
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  auto doc = ParseJson(text.str());
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  ASSERT_TRUE(doc->contains("result"));
  const auto& trials = r.at("fitness");
  ASSERT_EQ(trials.size(), 3u);
  // The worlds differ, so matching trial 1 bit for bit means trial 1 was recorded, not 0 or 2.
  ASSERT_NE(Bits(trials[1].get<double>()), Bits(trials[0].get<double>()));
  ASSERT_NE(Bits(trials[1].get<double>()), Bits(trials[2].get<double>()));
  EXPECT_EQ(Bits(doc->at("result").at("fitness").get<double>()), Bits(trials[1].get<double>()));
  EXPECT_EQ(
      doc->at("episode_seed").get<std::string>(),
      std::to_string(DeriveSeed(Load("a1-sine-n2.pbtxt").seed(), 0, 1, kSeedPurposeRobustness)));
  EXPECT_GT(doc->at("frames").get<double>(), 0);
  // A trial that is not played is bad input, refused before any simulation.
  EXPECT_EQ(WEXITSTATUS(std::system(
                (base + " --replay " + path + " --replay-trial 3 > /dev/null 2>&1").c_str())),
            2);
}

TEST(EpisodeTest, WrongGenomeSizeIsAnError) {
  simloid::Setup setup = Load("a1-sine-n2.pbtxt");
  auto r = RunEpisode(setup, std::vector<double>(7, 0.0), 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("51"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace simloid
