// Replay data (replay.h): recording never changes the fitness bits, frames come at 50 fps for
// any step length, the delta coding decodes to the world's own values, and a 25 s walk stays
// well under 2 MB; evo-worker eval --replay writes the same document.
#include "worker/episode/replay.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/json_io.h"
#include "common/seeds.h"
#include "common/setup_loader.h"
#include "tests/scratch_dir.h"
#include "worker/controllers/controller_registry.h"

namespace simloid {
namespace {

Setup Load(const std::string& file, std::vector<std::string> overrides = {}) {
  auto s =
      LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/" + file, std::move(overrides)});
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.ok() ? *s : Setup();
}

std::vector<double> ShippedGait(const Setup& setup) {
  auto g =
      ReadGenomeForLayout(*GenomeLayoutForSetup(setup), "sine",
                          std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/forward-sine-n2.genome");
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
  return g.ok() ? *g : std::vector<double>{};
}

uint64_t Bits(double d) {
  uint64_t u;
  std::memcpy(&u, &d, sizeof(u));
  return u;
}

// Running sums of one delta-coded series.
std::vector<double> Decode(const Json& series) {
  std::vector<double> out;
  double sum = 0;
  for (const auto& v : series) out.push_back(sum += v.get<double>());
  return out;
}

TEST(ReplayTest, RecordingKeepsTheFitnessBitsAndFitsTwoMegabytes) {
  // QuickStep too: its constraint order follows ODE's global RNG, the most fragile case.
  {
    // The earlier IDEAL gait with its scoring rule: it lasts past the init phase under QuickStep
    // (the shipped AX12 gait falls during it), so the recording spans the controller phase.
    simloid::Setup quick =
        Load("a1-sine-n2.pbtxt", {"task.episode_seconds=10", "simulation.solver=QUICKSTEP",
                                  "servo.model=IDEAL", "task.score_after_init=true"});
    auto old_gait = ReadGenomeForLayout(
        *GenomeLayoutForSetup(quick), "sine",
        std::string(SIMLOID_SOURCE_DIR) + "/tests/episode/data/old-forward-sine-n2.genome");
    ASSERT_TRUE(old_gait.ok()) << old_gait.error().message;
    ReplayRecorder replay;
    EpisodeOptions options;
    options.replay = &replay;
    auto plain = RunEpisode(quick, *old_gait, 3);
    auto recorded = RunEpisode(quick, *old_gait, 3, options);
    ASSERT_TRUE(plain.ok() && recorded.ok());
    EXPECT_EQ(Bits(plain->fitness), Bits(recorded->fitness));
    EXPECT_EQ(plain->steps, recorded->steps);
    EXPECT_GT(replay.frames(), 50u);  // past the 1 s init phase
  }
  simloid::Setup setup = Load("a1-sine-n2.pbtxt", {"task.episode_seconds=25"});
  auto genome = ShippedGait(setup);
  const uint64_t seed = EpisodeSeed(setup.seed(), false, 0);
  auto plain = RunEpisode(setup, genome, seed);
  ReplayRecorder replay;
  EpisodeOptions options;
  options.replay = &replay;
  auto recorded = RunEpisode(setup, genome, seed, options);
  ASSERT_TRUE(plain.ok() && recorded.ok());
  EXPECT_EQ(Bits(plain->fitness), Bits(recorded->fitness));
  EXPECT_EQ(plain->steps, recorded->steps);

  std::ostringstream out;
  replay.Write(out, setup, seed, *recorded);
  const std::string text = out.str();
  EXPECT_LT(text.size(), 2u << 20) << "a 25 s replay must stay well under 2 MB";
  auto doc = ParseJson(text);
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  EXPECT_EQ(doc->at("format").get<std::string>(), "simloid-replay");
  const double sim_seconds = recorded->sim_seconds;  // up to 1 s init + 25 s
  const size_t frames = static_cast<size_t>(doc->at("frames").get<double>());
  EXPECT_EQ(frames, static_cast<size_t>(std::llround(sim_seconds * 50)) + 1);
  EXPECT_EQ(doc->at("links").size(), 28u);
  EXPECT_EQ(doc->at("servos").size(), 19u);
  // The hip series ends where the walk ended (0.1 mm units): the shipped gait walks forward.
  std::vector<double> hip_x = Decode(doc->at("hip")[0]);
  ASSERT_EQ(hip_x.size(), frames);
  EXPECT_GT(hip_x.back() * 1e-4 - hip_x.front() * 1e-4, 1.0);
  // Quaternions decode to unit length.
  const auto& pelvis = doc->at("pose")[0];
  double n2 = 0;
  for (int k = 3; k < 7; ++k) n2 += std::pow(Decode(pelvis[k]).back() * 1e-4, 2);
  EXPECT_NEAR(n2, 1.0, 1e-3);
  // Feet touch the floor at some frames and leave it at others: the gait steps.
  size_t left_down = 0;
  for (const auto& c : doc->at("contact").at("left")) left_down += c.get<double>() > 0;
  EXPECT_GT(left_down, frames / 10);
  EXPECT_LT(left_down, frames);
}

TEST(ReplayTest, FiftyFramesPerSecondWhateverTheStep) {
  for (const char* step : {"0.005", "0.015"}) {
    simloid::Setup setup = Load("stand.pbtxt", {"task.episode_seconds=1", "task.init_seconds=0.5",
                                                std::string("simulation.step_seconds=") + step});
    ReplayRecorder replay;
    EpisodeOptions options;
    options.replay = &replay;
    auto r = RunEpisode(setup, {}, 1, options);
    ASSERT_TRUE(r.ok()) << r.error().message;
    std::ostringstream out;
    replay.Write(out, setup, 1, *r);
    auto doc = ParseJson(out.str());
    ASSERT_TRUE(doc.ok());
    std::vector<double> t = Decode(doc->at("t"));
    // 1.5 s at 50 fps: frames 0..75, and the final state when it falls between two frames.
    ASSERT_GE(t.size(), 76u) << step;
    ASSERT_LE(t.size(), 77u) << step;
    for (size_t k = 1; k + 1 < t.size(); ++k) {
      // Frame k is the first step at or after k/50 s.
      EXPECT_GE(t[k], 20.0 * k - 0.5) << step << " frame " << k;
      EXPECT_LT(t[k], 20.0 * k + std::stod(step) * 1000 + 0.5) << step << " frame " << k;
    }
    EXPECT_NEAR(t.back(), r->sim_seconds * 1000, 0.5) << "the last frame is the final state";
  }
}

int RunCommand(const std::string& cmd, std::string* out) {
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p.get())) > 0) out->append(buf, n);
  int status = pclose(p.release());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ReplayTest, EvalWritesTheReplayWithTheSameFitness) {
  const std::string file = testing_support::ScratchPath("walk.replay.json");
  const std::string base =
      std::string(EVO_WORKER_PATH) + " eval --json --setup " + SIMLOID_SOURCE_DIR +
      "/deploy/setups/a1-sine-n2.pbtxt --set task.episode_seconds=3 --genome " +
      SIMLOID_SOURCE_DIR + "/deploy/gaits/forward-sine-n2.genome";
  std::string with, without;
  ASSERT_EQ(RunCommand(base + " --replay " + file, &with), 0) << with;
  ASSERT_EQ(RunCommand(base, &without), 0) << without;
  auto a = ParseJson(with), b = ParseJson(without);
  ASSERT_TRUE(a.ok() && b.ok()) << with << without;
  EXPECT_EQ(Bits(a->at("fitness").get<double>()), Bits(b->at("fitness").get<double>()));
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  auto doc = ParseJson(text.str());
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  EXPECT_EQ(Bits(doc->at("result").at("fitness").get<double>()),
            Bits(a->at("fitness").get<double>()));
  EXPECT_EQ(doc->at("episode_seed").get<std::string>(), a->at("episode_seed").get<std::string>());

  std::string err;
  EXPECT_EQ(RunCommand(base + " --replay /nonexistent-dir/x.json 2>&1", &err), 2);
  EXPECT_NE(err.find("/nonexistent-dir/x.json"), std::string::npos) << err;
}

}  // namespace
}  // namespace simloid
