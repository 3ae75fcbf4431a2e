// Gait figures of shipped gaits played through RunEpisode: the steered forward gait steps with
// both feet in turn, the turning gait spins without lifting its left foot, and tracking the
// gait changes no fitness bit (the figures the gaits' headers record, also checked by
// tests/episode's ShippedEvolvedGaitsReplayTheirHeaders).
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/json_io.h"
#include "common/seeds.h"
#include "common/setup_loader.h"
#include "worker/controllers/controller_registry.h"
#include "worker/episode/episode.h"

namespace simloid {
namespace {

EpisodeResult Play(const std::string& setup_file, const std::string& genome_file,
                   std::vector<std::string> overrides = {}) {
  auto setup = LoadSetup(
      {std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/" + setup_file, std::move(overrides)});
  EXPECT_TRUE(setup.ok()) << (setup.ok() ? "" : setup.error().message);
  if (!setup.ok()) return {};
  auto genome =
      ReadGenomeForSetup(*setup, std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/" + genome_file);
  EXPECT_TRUE(genome.ok()) << (genome.ok() ? "" : genome.error().message);
  if (!genome.ok()) return {};
  auto r = RunEpisode(*setup, *genome, EpisodeSeed(setup->seed(), false, 0));
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? *r : EpisodeResult{};
}

TEST(GaitEpisode, SteeredForwardGaitSteps) {
  const EpisodeResult r = Play("steer-sine-n2.pbtxt", "forward-sine-n2-steer.genome");
  EXPECT_FALSE(r.aborted) << r.abort_reason;
  // The fitness its header and tests/episode record, bit for bit: tracking changed nothing.
  EXPECT_EQ(r.fitness, 2.252227805052712);
  const gait::GaitFigures& g = r.gait;
  EXPECT_GE(g.left.median_clearance_m, 0.005);
  EXPECT_GE(g.right.median_clearance_m, 0.005);
  EXPECT_GE(g.alternation, 0.8);
  EXPECT_GE(g.left.touchdowns, 5);
  EXPECT_GE(g.right.touchdowns, 5);
  EXPECT_NEAR(g.controller_seconds, 10.0, 1e-9);
}

TEST(GaitEpisode, TurningGaitSpinsWithoutLiftingItsLeftFoot) {
  const EpisodeResult r = Play("cma-turn-sine.pbtxt", "turn-sine.genome");
  EXPECT_FALSE(r.aborted) << r.abort_reason;
  EXPECT_EQ(r.fitness, 1898.8057604445871);
  const gait::GaitFigures& g = r.gait;
  EXPECT_EQ(g.left.touchdowns, 0);
  EXPECT_LT(g.left.median_clearance_m, 0.005);
  EXPECT_LT(g.alternation, 0.8);
  // It turns on its soles: hundreds of degrees of stance yaw.
  EXPECT_GT(g.left.stance_yaw_deg, 360);
}

// task.step_rule in the episode: the skate keeps nothing of its distance, the steered walk
// nearly all, and the score is the task's times the factor the figures earn.
TEST(GaitEpisode, StepRuleScalesTheScoreByTheGaitsFigures) {
  const std::vector<std::string> rule = {
      "task.step_rule.min_swing_clearance_m=0.005", "task.step_rule.min_steps_per_second=0.5",
      "task.step_rule.min_alternation=0.8", "task.step_rule.max_slip_fraction=0.1"};
  std::vector<std::string> skate_sets = rule;
  skate_sets.push_back("task.episode_seconds=25");
  const EpisodeResult skate =
      Play("steer-sine-n2.pbtxt", "forward-sine-n2-steer-25s.genome", skate_sets);
  EXPECT_EQ(skate.task_fitness, 4.7915449553301181);  // the distance, untouched
  EXPECT_EQ(skate.step_factor, 0.0);
  EXPECT_EQ(skate.fitness, 0.0);
  const EpisodeResult walk = Play("steer-sine-n2.pbtxt", "forward-sine-n2-steer.genome", rule);
  EXPECT_EQ(walk.task_fitness, 2.252227805052712);
  EXPECT_GT(walk.step_factor, 0.9);
  EXPECT_LT(walk.step_factor, 1.0);  // it slips 12 % on the right, above the 10 % bound
  EXPECT_EQ(walk.fitness, walk.task_fitness * walk.step_factor);
  // Off (the default): the factor is 1 and the score the task's.
  const EpisodeResult off = Play("steer-sine-n2.pbtxt", "forward-sine-n2-steer.genome");
  EXPECT_EQ(off.step_factor, 1.0);
  EXPECT_EQ(off.fitness, off.task_fitness);
}

// The 25 s gait's 4.79 m are made without a step: both soles stay on the floor and skate
// (nothing but these figures says so).
TEST(GaitEpisode, The25SecondGaitSkates) {
  const EpisodeResult r =
      Play("steer-sine-n2.pbtxt", "forward-sine-n2-steer-25s.genome", {"task.episode_seconds=25"});
  EXPECT_EQ(r.fitness, 4.7915449553301181);
  const gait::GaitFigures& g = r.gait;
  EXPECT_LE(g.touchdowns, 2);
  EXPECT_LT(g.left.median_clearance_m, 0.002);
  EXPECT_LT(g.right.median_clearance_m, 0.002);
  EXPECT_LT(g.left.max_lift_m, 0.003);
  EXPECT_LT(g.right.max_lift_m, 0.003);
  EXPECT_GT(g.left.slip, 0.9);
  EXPECT_GT(g.double_support, 0.9);
}

// A genome's K episodes: the aggregate carries each figure's mean over them.
TEST(GaitEpisode, EvaluateGenomeAveragesTheEpisodesFigures) {
  auto setup = LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/steer-sine-n2.pbtxt",
                          {"task.episode_seconds=2", "evaluation.episodes=3"}});
  ASSERT_TRUE(setup.ok()) << setup.error().message;
  auto suite = LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/suites/standard.pbtxt", {}});
  ASSERT_TRUE(suite.ok()) << suite.error().message;
  *setup->mutable_randomization() = suite->randomization();
  auto genome = ReadGenomeForSetup(
      *setup, std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/forward-sine-n2-steer.genome");
  ASSERT_TRUE(genome.ok()) << genome.error().message;
  auto all = EvaluateGenome(*setup, *genome, EpisodeSeed(setup->seed(), false, 0));
  ASSERT_TRUE(all.ok()) << all.error().message;
  ASSERT_EQ(all->episodes.size(), 3u);
  std::vector<gait::GaitFigures> each;
  for (const auto& e : all->episodes) each.push_back(e.gait);
  // The worlds differ, so the mean is not one episode's figure.
  EXPECT_NE(each[0].left.slip, each[1].left.slip);
  const gait::GaitFigures mean = gait::MeanGaitFigures(each);
  EXPECT_EQ(all->aggregate.gait.left.slip, mean.left.slip);
  EXPECT_EQ(all->aggregate.gait.right.median_clearance_m, mean.right.median_clearance_m);
  EXPECT_EQ(all->aggregate.gait.touchdowns, mean.touchdowns);
  EXPECT_NEAR(all->aggregate.gait.left.slip,
              (each[0].left.slip + each[1].left.slip + each[2].left.slip) / 3, 1e-15);
}

Json RunJson(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  if (!p) return Json::object();
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p.get())) > 0) out.append(buf, n);
  auto parsed = ParseJson(out);
  EXPECT_TRUE(parsed.ok()) << cmd << " printed: " << out;
  return parsed.ok() ? *parsed : Json::object();
}

void ExpectGaitObject(const Json& g, const std::string& where) {
  ASSERT_TRUE(g.is_object()) << where;
  for (const char* key :
       {"touchdowns", "alternation", "double_support", "left", "right", "max_hip_drop_m",
        "max_tilt_deg", "init_displacement_m", "init_yaw_deg", "controller_seconds"})
    EXPECT_TRUE(g.contains(key)) << where << ": " << key;
  for (const char* foot : {"left", "right"})
    for (const char* key :
         {"touchdowns", "scuffs", "steps_per_second", "median_clearance_m", "max_clearance_m",
          "max_lift_m", "stance_height_m", "deepest_m", "slip", "stance_yaw_deg"})
      EXPECT_TRUE(g.contains(foot) && g.at(foot).contains(key)) << where << ": " << foot << key;
}

// eval --json, robustness --json and the replay header carry the figures, next to the keys
// scripts parse, which stay as they were.
TEST(GaitReport, EvalRobustnessAndReplayCarryTheFigures) {
  const std::string src = SIMLOID_SOURCE_DIR;
  const std::string replay = testing::TempDir() + "gait-replay.json";
  std::remove(replay.c_str());
  const std::string setup = " --setup " + src + "/deploy/setups/steer-sine-n2.pbtxt --genome " +
                            src + "/deploy/gaits/forward-sine-n2-steer.genome";
  Json e = RunJson(std::string(EVO_WORKER_PATH) + " eval --json" + setup + " --replay " + replay);
  for (const char* key : {"fitness", "sim_seconds", "steps", "aborted", "abort_reason"})
    EXPECT_TRUE(e.contains(key)) << key;
  ASSERT_TRUE(e.contains("gait"));
  ExpectGaitObject(e.at("gait"), "eval");
  EXPECT_EQ(e.at("fitness").get<double>(), 2.252227805052712);
  EXPECT_GE(e.at("gait").at("alternation").get<double>(), 0.8);

  std::ifstream in(replay);
  ASSERT_TRUE(in) << replay;
  std::stringstream text;
  text << in.rdbuf();
  auto doc = ParseJson(text.str());
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  EXPECT_EQ(doc->at("version").get<int>(), 1);
  ASSERT_TRUE(doc->contains("gait"));
  ExpectGaitObject(doc->at("gait"), "replay");
  EXPECT_EQ(DumpJson(doc->at("gait")), DumpJson(e.at("gait")));

  Json r =
      RunJson(std::string(EVO_WORKER_PATH) + " robustness --json --trials 3" + setup +
              " --set task.episode_seconds=2 --suite " + src + "/deploy/suites/standard.pbtxt");
  for (const char* key : {"trials", "fitness", "q50", "abort_reasons"})
    EXPECT_TRUE(r.contains(key)) << key;
  ASSERT_TRUE(r.contains("gait") && r.contains("gait_median"));
  ASSERT_EQ(r.at("gait").size(), 3u);
  for (const auto& g : r.at("gait")) ExpectGaitObject(g, "robustness trial");
  ExpectGaitObject(r.at("gait_median"), "robustness median");
}

}  // namespace
}  // namespace simloid
