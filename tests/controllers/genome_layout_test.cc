// Genome sizes and names for every controller configuration (table 4.1, table A.1, §4.3.4),
// and the registry's validation.
#include <gtest/gtest.h>

#include <numbers>

#include "common/genome/servo_groups.h"
#include "common/setup_loader.h"
#include "tests/controllers/bioloid_servos.h"
#include "tests/controllers/test_setups.h"
#include "worker/controllers/controller_registry.h"

namespace simloid {
namespace {
using testing::NeuralSetup;
using testing::SineSetup;

using testing::BioloidServos;

TEST(GenomeLayout, SineSizesForEveryHarmonicCount) {
  for (uint32_t n = 0; n <= 5; ++n) {
    auto sym = DescribeGenome(SineSetup(n, true), BioloidServos());
    auto full = DescribeGenome(SineSetup(n, false), BioloidServos());
    ASSERT_TRUE(sym.ok() && full.ok());
    EXPECT_EQ(sym->size(), 10 * (1 + 2 * n) + 1) << "symmetric N=" << n;
    EXPECT_EQ(full->size(), 19 * (1 + 2 * n) + 1) << "full N=" << n;
  }
  // Table A.1's parameter counts.
  EXPECT_EQ(DescribeGenome(SineSetup(1, true), BioloidServos())->size(), 31u);
  EXPECT_EQ(DescribeGenome(SineSetup(2, true), BioloidServos())->size(), 51u);
  EXPECT_EQ(DescribeGenome(SineSetup(3, true), BioloidServos())->size(), 71u);
}

TEST(GenomeLayout, SineNamesRangesAndOrder) {
  auto layout = DescribeGenome(SineSetup(2, true), BioloidServos());
  ASSERT_TRUE(layout.ok());
  const auto& g = *layout;
  EXPECT_EQ(g[0].name, "frequency");
  EXPECT_EQ(g[1].name, "shoulder_pitch.a0");
  EXPECT_EQ(g[2].name, "shoulder_pitch.a1");
  EXPECT_EQ(g[3].name, "shoulder_pitch.b1");
  EXPECT_EQ(g[4].name, "shoulder_pitch.a2");
  EXPECT_EQ(g[5].name, "shoulder_pitch.b2");
  EXPECT_EQ(g[6].name, "shoulder_roll.a0");
  EXPECT_EQ(g[46].name, "waist.a0");
  EXPECT_EQ(g[50].name, "waist.b2");
  for (const Gene& gene : g) {
    EXPECT_DOUBLE_EQ(gene.min, -std::numbers::pi) << gene.name;
    EXPECT_DOUBLE_EQ(gene.max, std::numbers::pi) << gene.name;
    EXPECT_EQ(gene.init, 0.0) << gene.name;
  }
  auto full = DescribeGenome(SineSetup(1, false), BioloidServos());
  EXPECT_EQ((*full)[1].name, "r_shoulder_pitch.a0");
  EXPECT_EQ((*full)[4].name, "l_shoulder_pitch.a0");
  EXPECT_EQ((*full)[37].name, "r_knee.a0");
}

TEST(GenomeLayout, NeuralSizesNamesAndInitialWeights) {
  auto full = DescribeGenome(NeuralSetup(false), BioloidServos());
  auto sym = DescribeGenome(NeuralSetup(true), BioloidServos());
  ASSERT_TRUE(full.ok() && sym.ok());
  EXPECT_EQ(full->size(), 61u);
  EXPECT_EQ(sym->size(), 34u);
  const char* osc[4] = {"osc.w11", "osc.w12", "osc.w21", "osc.w22"};
  const double init[4] = {1.1, 0.7, -0.7, 1.1};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ((*full)[i].name, osc[i]);
    EXPECT_EQ((*full)[i].init, init[i]);
  }
  EXPECT_EQ((*full)[4].name, "r_shoulder_pitch.w1");
  EXPECT_EQ((*full)[5].name, "r_shoulder_pitch.w2");
  EXPECT_EQ((*full)[6].name, "r_shoulder_pitch.theta");
  EXPECT_EQ((*full)[4 + 3 * 12].name, "r_knee.w1");
  EXPECT_EQ((*full)[60].name, "waist.theta");
  EXPECT_EQ((*sym)[4].name, "shoulder_pitch.w1");
  EXPECT_EQ((*sym)[33].name, "waist.theta");
  for (size_t i = 0; i < full->size(); ++i) {
    EXPECT_EQ((*full)[i].min, -4.0);
    EXPECT_EQ((*full)[i].max, 4.0);
    if (i >= 4) {
      EXPECT_EQ((*full)[i].init, 0.0);
    }
  }
}

TEST(GenomeLayout, GenelessControllers) {
  simloid::Setup s = DefaultSetup();
  s.mutable_controller()->set_type("pose");
  EXPECT_TRUE(DescribeGenome(s, BioloidServos())->empty());
  s.mutable_controller()->set_type("keyframe");
  EXPECT_TRUE(DescribeGenome(s, BioloidServos())->empty());
}

TEST(GenomeLayout, PairsAreFoundByPrefixOnly) {
  // An unpaired l_ servo keeps its own function; pairs need both sides.
  std::vector<std::string> names = {"l_a", "r_a", "l_lonely", "neck"};
  auto groups = GroupServos(names, true);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0].name, "a");
  EXPECT_EQ(groups[0].primary, 0);
  EXPECT_EQ(groups[0].mirror, 1);
  EXPECT_EQ(groups[1].name, "l_lonely");
  EXPECT_EQ(groups[1].mirror, -1);
  EXPECT_EQ(groups[2].name, "neck");
  // The primary of a pair is the left servo even when the right comes first.
  auto bioloid = GroupServos(BioloidServos(), true);
  ASSERT_EQ(bioloid.size(), 10u);
  EXPECT_EQ(BioloidServos()[bioloid[6].primary], "l_knee");
  EXPECT_EQ(BioloidServos()[bioloid[6].mirror], "r_knee");
}

TEST(ControllerRegistry, UnknownTypeListsTheKnownOnes) {
  simloid::Setup s = DefaultSetup();
  s.mutable_controller()->set_type("tcp");
  auto r = CreateController(s, BioloidServos(), {});
  ASSERT_FALSE(r.ok());
  for (const char* name : {"tcp", "pose", "keyframe", "sine", "neural_oscillator"})
    EXPECT_NE(r.error().message.find(name), std::string::npos) << r.error().message;
  EXPECT_FALSE(DescribeGenome(s, BioloidServos()).ok());
}

TEST(ControllerRegistry, WrongGenomeSizeNamesBothSizes) {
  std::vector<double> genome(50, 0.0);
  auto r = CreateController(SineSetup(2, true), BioloidServos(), genome);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("51"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("50"), std::string::npos) << r.error().message;
  std::vector<double> one(1, 0.0);
  simloid::Setup pose = DefaultSetup();
  EXPECT_FALSE(CreateController(pose, BioloidServos(), one).ok());
}

TEST(ControllerRegistry, PoseHoldsNamedAnglesAndRejectsUnknownServos) {
  simloid::Setup s = DefaultSetup();
  s.mutable_controller()->set_type("pose");
  (*s.mutable_controller()->mutable_pose()->mutable_angles_rad())["r_knee"] = -0.5;
  auto c = CreateController(s, BioloidServos(), {});
  ASSERT_TRUE(c.ok()) << c.error().message;
  std::vector<double> targets(19, 9.0);
  (*c)->Compute(ControllerInputs{}, targets);
  for (size_t i = 0; i < targets.size(); ++i)
    EXPECT_EQ(targets[i], BioloidServos()[i] == "r_knee" ? -0.5 : 0.0);
  (*s.mutable_controller()->mutable_pose()->mutable_angles_rad())["r_kne"] = 0.1;
  auto bad = CreateController(s, BioloidServos(), {});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("r_kne"), std::string::npos);
}

TEST(ControllerRegistry, LayoutForSetupReadsTheUrdfServoOrder) {
  auto names = ServoNamesForSetup(DefaultSetup());
  ASSERT_TRUE(names.ok()) << names.error().message;
  EXPECT_EQ(*names, BioloidServos());
  auto layout = GenomeLayoutForSetup(SineSetup(2, true));
  ASSERT_TRUE(layout.ok());
  EXPECT_EQ(layout->size(), 51u);
}

TEST(ControllerRegistry, LayoutForSetupFailsWithoutModel) {
  simloid::Setup s = SineSetup(1, true);
  s.mutable_robot()->set_model("/nonexistent/robot.urdf");
  auto layout = GenomeLayoutForSetup(s);
  ASSERT_FALSE(layout.ok());
  EXPECT_NE(layout.error().message.find("/nonexistent/robot.urdf"), std::string::npos)
      << layout.error().message;
}

// The layouts (common/genome) and the factories are registered apart; a type in one table only
// would be a run the master accepts and no worker can play, or the other way round.
TEST(ControllerRegistry, EveryControllerHasALayoutAndEveryLayoutAController) {
  EXPECT_EQ(ControllerNames(), ControllerTypesWithLayouts());
}

}  // namespace
}  // namespace simloid
