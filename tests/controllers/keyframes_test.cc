// Keyframe-transition motions (§4.1): the file format, its file:line errors, and playback.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "common/setup_loader.h"
#include "tests/controllers/bioloid_servos.h"
#include "tests/scratch_dir.h"
#include "worker/controllers/controller_registry.h"
#include "worker/controllers/keyframes.h"

namespace simloid {
namespace {

using testing::BioloidServos;
using testing::ServoIndex;

const char* kWalk = R"(# four keyframes, a lead-in and a loop
units deg
servos r_hip_pitch l_hip_pitch r_knee
keyframe stand 0 0 0
keyframe crouch 10 10 -20    # lead-in target
keyframe left 20 -20 -20
keyframe right -20 20 -20
transition stand crouch 1.0
transition crouch left 0.5
transition left right 0.5
transition right left 0.5
start stand
)";

double Deg(double d) { return d * std::numbers::pi / 180.0; }

std::vector<double> Play(const KeyframePlayer& p, double t) {
  std::vector<double> targets(19, 0.0);
  p.Sample(t, targets);
  return targets;
}

TEST(Keyframes, ParsesAndPlaysLeadInThenLoop) {
  auto motion = ParseKeyframes(kWalk, "walk.kf");
  ASSERT_TRUE(motion.ok()) << motion.error().message;
  EXPECT_EQ(motion->keyframes.size(), 4u);
  auto player = KeyframePlayer::Create(*motion, BioloidServos());
  ASSERT_TRUE(player.ok()) << player.error().message;
  EXPECT_DOUBLE_EQ(player->lead_in_seconds(), 1.5);
  EXPECT_DOUBLE_EQ(player->cycle_seconds(), 1.0);
  const int rh = ServoIndex("r_hip_pitch"), lh = ServoIndex("l_hip_pitch"),
            rk = ServoIndex("r_knee");
  EXPECT_EQ(Play(*player, 0)[rh], 0.0);
  EXPECT_NEAR(Play(*player, 0.5)[rh], Deg(5), 1e-12);  // halfway stand -> crouch
  EXPECT_NEAR(Play(*player, 1.0)[rk], Deg(-20), 1e-12);
  EXPECT_NEAR(Play(*player, 1.25)[lh], Deg(-5), 1e-12);  // halfway crouch -> left
  EXPECT_NEAR(Play(*player, 1.5)[rh], Deg(20), 1e-12);
  EXPECT_NEAR(Play(*player, 1.75)[rh], 0.0, 1e-12);
  EXPECT_NEAR(Play(*player, 2.0)[rh], Deg(-20), 1e-12);
  EXPECT_NEAR(Play(*player, 2.5)[rh], Deg(20), 1e-12);  // back at "left": the loop
  EXPECT_NEAR(Play(*player, 100.25)[rh], Play(*player, 1.75)[rh], 1e-9);
  // Servos the motion does not name hold zero.
  EXPECT_EQ(Play(*player, 1.7)[ServoIndex("waist")], 0.0);
}

TEST(Keyframes, HoldsTheLastKeyframeWithoutALoop) {
  auto motion =
      ParseKeyframes("servos waist\nkeyframe a 0\nkeyframe b 0.5\ntransition a b 2\n", "x");
  ASSERT_TRUE(motion.ok()) << motion.error().message;
  auto player = KeyframePlayer::Create(*motion, BioloidServos());
  ASSERT_TRUE(player.ok());
  EXPECT_NEAR(Play(*player, 1)[18], 0.25, 1e-12);
  EXPECT_EQ(Play(*player, 2)[18], 0.5);
  EXPECT_EQ(Play(*player, 50)[18], 0.5);
}

TEST(Keyframes, Ax12UnitsAreTheServoSteps) {
  auto motion = ParseKeyframes("units ax12\nservos waist\nkeyframe a 512\nkeyframe b 1023\n", "x");
  ASSERT_TRUE(motion.ok()) << motion.error().message;
  EXPECT_EQ(motion->keyframes[0].angles_rad[0], 0.0);
  EXPECT_NEAR(motion->keyframes[1].angles_rad[0], Deg(511 * 300.0 / 1024), 1e-12);
  EXPECT_NEAR(kAx12StepRad, Deg(300.0 / 1024), 1e-15);
  EXPECT_EQ(AngleToAx12Units(0.0), 512);
  EXPECT_EQ(AngleToAx12Units(10.0), 1023);  // clamped to the servo's range
  EXPECT_EQ(AngleToAx12Units(-10.0), 0);
  EXPECT_EQ(QuantizeToAx12(kAx12StepRad * 3.4), 3 * kAx12StepRad);
}

TEST(Keyframes, FormatRoundTripsExactly) {
  auto motion = ParseKeyframes(kWalk, "walk.kf");
  ASSERT_TRUE(motion.ok());
  for (KeyframeUnits u : {KeyframeUnits::kRadians, KeyframeUnits::kDegrees}) {
    auto again = ParseKeyframes(FormatKeyframes(*motion, u, "a comment\nover two lines"), "again");
    ASSERT_TRUE(again.ok()) << again.error().message;
    ASSERT_EQ(again->keyframes.size(), motion->keyframes.size());
    for (size_t k = 0; k < motion->keyframes.size(); ++k) {
      EXPECT_EQ(again->keyframes[k].name, motion->keyframes[k].name);
      for (size_t i = 0; i < motion->servos.size(); ++i)
        EXPECT_NEAR(again->keyframes[k].angles_rad[i], motion->keyframes[k].angles_rad[i], 1e-15);
    }
    EXPECT_EQ(again->transitions.size(), 4u);
    EXPECT_EQ(again->start, motion->start);
  }
}

// Every rejected file names file:line and what was expected.
struct BadFile {
  const char* text;
  const char* where;
  const char* what;
};

TEST(Keyframes, ErrorsNameFileAndLine) {
  const BadFile cases[] = {
      {"servos a b\nkeyframe k 1\n", "bad.kf:2:", "has 1 values, expected 2"},
      {"keyframe k 1\n", "bad.kf:1:", "before the 'servos' line"},
      {"servos a\nkeyframe k x\n", "bad.kf:2:", "expected a number, got 'x'"},
      {"servos a\nkeyframe k 1\nkeyframe k 2\n", "bad.kf:3:", "already defined on line 2"},
      {"servos a\nkeyframe k 1\n\ntransition k q 1\n", "bad.kf:4:", "unknown keyframe 'q'"},
      {"servos a\nkeyframe k 1\ntransition k k 0\n", "bad.kf:3:", "expected seconds > 0"},
      {"servos a\nkeyframe k 1\ntransition k k -1\n", "bad.kf:3:", "expected seconds > 0"},
      {"servos a\nkeyframe k 1\nkeyframe j 1\ntransition k j 1\ntransition k k 1\n",
       "bad.kf:5:", "already has an outgoing transition (line 4)"},
      {"servos a\nkeyframe k 1\nstart nowhere\n", "bad.kf:3:", "unknown keyframe 'nowhere'"},
      {"servos a a\n", "bad.kf:1:", "listed twice"},
      {"units grad\n", "bad.kf:1:", "unknown units 'grad'"},
      {"servos a\nkeyframe k 1\npose k\n", "bad.kf:3:", "unknown directive 'pose'"},
      {"units ax12\nservos a\nkeyframe k 2000\n", "bad.kf:3:", "whole AX-12 unit 0..1023"},
      {"servos a\nkeyframe k 1\nservos b\n", "bad.kf:3:", "second 'servos' line"},
      {"servos a\nkeyframe k nan\n", "bad.kf:2:", "expected a number"},
  };
  for (const BadFile& c : cases) {
    auto r = ParseKeyframes(c.text, "bad.kf");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().message.rfind(c.where, 0), 0u) << r.error().message;
    EXPECT_NE(r.error().message.find(c.what), std::string::npos) << r.error().message;
  }
  auto empty = ParseKeyframes("# nothing\nservos a\n", "empty.kf");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().message.find("empty.kf: no keyframes"), std::string::npos);
}

TEST(Keyframes, UnknownServoNamesTheServosLine) {
  auto motion = ParseKeyframes("# robot mismatch\nservos r_knee r_tail\nkeyframe k 0 0\n", "m.kf");
  ASSERT_TRUE(motion.ok());
  auto player = KeyframePlayer::Create(*motion, BioloidServos());
  ASSERT_FALSE(player.ok());
  EXPECT_EQ(player.error().message.rfind("m.kf:2: servo 'r_tail' is not in the robot", 0), 0u)
      << player.error().message;
}

TEST(Keyframes, ControllerLoadsTheSetupsFile) {
  const std::string path = testing_support::ScratchPath("walk.kf");
  {
    std::ofstream out(path);
    out << kWalk;
  }
  simloid::Setup s = DefaultSetup();
  s.mutable_controller()->set_type("keyframe");
  s.mutable_controller()->mutable_keyframe()->set_file(path);
  auto c = CreateController(s, BioloidServos(), {});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ((*c)->update_period_seconds(), 0.0);
  std::vector<double> t(19);
  ControllerInputs in;
  in.time = 1.5;
  (*c)->Compute(in, t);
  EXPECT_NEAR(t[ServoIndex("r_hip_pitch")], Deg(20), 1e-12);

  s.mutable_controller()->mutable_keyframe()->set_file(path + ".missing");
  auto missing = CreateController(s, BioloidServos(), {});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find(".missing"), std::string::npos);
  s.mutable_controller()->mutable_keyframe()->set_file("");
  EXPECT_FALSE(CreateController(s, BioloidServos(), {}).ok());
}

}  // namespace
}  // namespace simloid
