// Keyframe export (§5.2): an export plays back in the keyframe controller within one AX-12 step
// of the original targets, one period loops, and the .mtn file follows RoboPlus's layout.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "common/setup_loader.h"
#include "tests/controllers/bioloid_servos.h"
#include "tests/controllers/test_setups.h"
#include "worker/controllers/controller_registry.h"
#include "worker/controllers/keyframe_controller.h"
#include "worker/controllers/keyframe_export.h"
#include "worker/controllers/sine_controller.h"

namespace simloid {
namespace {
using testing::SineSetup;

using testing::BioloidServos;
using testing::ServoIndex;

// A genome of moderate amplitudes (0.6 rad) so no target leaves the AX-12's +-150 degrees.
std::vector<double> Genome(size_t n, uint32_t seed, double frequency_gene) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  std::vector<double> g(n);
  for (double& x : g) x = u(rng);
  g[0] = frequency_gene;
  return g;
}

std::vector<double> TargetsAt(Controller& c, double t) {
  std::vector<double> targets(19, 0.0);
  ControllerInputs in;
  in.time = t;
  c.Compute(in, targets);
  return targets;
}

// The exported file text is parsed back, so the test covers the writer and the reader too.
std::unique_ptr<Controller> PlayBack(const KeyframeMotion& motion) {
  auto text = FormatKeyframes(motion, KeyframeUnits::kAx12, "test export");
  auto parsed = ParseKeyframes(text, "export.kf");
  EXPECT_TRUE(parsed.ok()) << parsed.error().message;
  auto c = CreateKeyframeController(*parsed, BioloidServos());
  EXPECT_TRUE(c.ok()) << c.error().message;
  return std::move(c).value();
}

constexpr double kOneStep = kAx12StepRad * (1 + 1e-9);

TEST(KeyframeExport, RecordingPlaysBackWithinOneQuantizationStep) {
  simloid::Setup s = SineSetup(2);
  auto genome = Genome(51, 3, -0.5);
  auto make = [&] { return CreateController(s, BioloidServos(), genome); };
  RecordOptions options;
  options.hz = 10;
  options.seconds = 5;
  auto motion = RecordKeyframes(make, BioloidServos(), options);
  ASSERT_TRUE(motion.ok()) << motion.error().message;
  ASSERT_EQ(motion->keyframes.size(), 51u);
  auto original = std::move(make()).value();
  auto played = PlayBack(*motion);
  for (int k = 0; k <= 50; ++k) {
    const double t = k / 10.0;
    auto a = TargetsAt(*original, t), b = TargetsAt(*played, t);
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_LE(std::abs(a[i] - b[i]), kOneStep) << BioloidServos()[i] << " t=" << t;
      // Quantized: every played keyframe angle is a whole number of steps.
      EXPECT_NEAR(b[i] / kAx12StepRad, std::round(b[i] / kAx12StepRad), 1e-6);
    }
  }
  // After the recording the last keyframe is held.
  EXPECT_EQ(TargetsAt(*played, 60.0), TargetsAt(*played, 5.0));
}

double SinePeriodSeconds(const Setup& s, const std::vector<double>& genome) {
  return 1.0 / SineFrequencyHz(s.controller().sine(), genome[0]);
}

// One full step of a sine gait at 10 keyframes per second, as `export-keyframes --period` does.
Result<KeyframeMotion> RecordOneSinePeriod(const Setup& s, const std::vector<double>& genome) {
  auto make = [&] { return CreateController(s, BioloidServos(), genome); };
  RecordOptions options;
  options.hz = 10;
  options.period = true;
  options.period_seconds = SinePeriodSeconds(s, genome);
  return RecordKeyframes(make, BioloidServos(), options);
}

TEST(KeyframeExport, OneSinePeriodLoopsForever) {
  simloid::Setup s = SineSetup(2);
  auto genome = Genome(51, 4, -1.0);
  const double period = SinePeriodSeconds(s, genome);
  auto make = [&] { return CreateController(s, BioloidServos(), genome); };
  auto motion = RecordOneSinePeriod(s, genome);
  ASSERT_TRUE(motion.ok()) << motion.error().message;
  const size_t n = motion->keyframes.size();
  EXPECT_EQ(n, static_cast<size_t>(std::lround(period * 10)));
  EXPECT_EQ(motion->transitions.size(), n);  // closed loop
  auto original = std::move(make()).value();
  auto played = PlayBack(*motion);
  for (int cycle = 0; cycle < 4; ++cycle) {
    for (size_t i = 0; i < n; ++i) {
      const double t = cycle * period + i * period / n;
      auto a = TargetsAt(*original, t), b = TargetsAt(*played, t);
      for (size_t j = 0; j < a.size(); ++j)
        ASSERT_LE(std::abs(a[j] - b[j]), kOneStep) << "cycle " << cycle << " keyframe " << i;
    }
  }
}

TEST(KeyframeExport, EstimatesTheNeuralOscillatorsPeriod) {
  simloid::Setup s = DefaultSetup();
  s.mutable_controller()->set_type("neural_oscillator");
  std::vector<double> genome(61, 0.0);
  const double a = 1.1, phi = 0.5;
  genome[0] = a * std::cos(phi), genome[1] = a * std::sin(phi);
  genome[2] = -a * std::sin(phi), genome[3] = a * std::cos(phi);
  genome[4 + 3 * ServoIndex("r_knee")] = 0.5;  // r_knee.w1
  auto make = [&] { return CreateController(s, BioloidServos(), genome); };
  auto estimate = EstimatePeriod(make, 19, 30, 0.05);
  ASSERT_TRUE(estimate.ok()) << estimate.error().message;
  // ~12.58 net updates per period at 20 Hz (figure 4.8: about 8 periods per 100 updates).
  EXPECT_NEAR(estimate->first, 12.58 * 0.05, 0.02);

  RecordOptions options;
  options.hz = 20;
  options.period = true;
  options.seconds = 30;
  auto motion = RecordKeyframes(make, BioloidServos(), options);
  ASSERT_TRUE(motion.ok()) << motion.error().message;
  EXPECT_EQ(motion->transitions.size(), motion->keyframes.size());

  // A motionless controller has no period: a clear error, not a division by zero.
  std::vector<double> still(61, 0.0);
  auto none =
      EstimatePeriod([&] { return CreateController(s, BioloidServos(), still); }, 19, 10, 0.05);
  ASSERT_FALSE(none.ok());
}

TEST(KeyframeExport, ClipsToJointLimitsBeforeQuantizing) {
  simloid::Setup s = DefaultSetup();
  s.mutable_controller()->set_type("pose");
  (*s.mutable_controller()->mutable_pose()->mutable_angles_rad())["r_knee"] = -3.0;
  auto make = [&] { return CreateController(s, BioloidServos(), {}); };
  RecordOptions options;
  options.seconds = 0.2;
  options.limits.assign(19, {-2.0, 2.0});
  auto motion = RecordKeyframes(make, BioloidServos(), options);
  ASSERT_TRUE(motion.ok());
  EXPECT_NEAR(motion->keyframes[0].angles_rad[ServoIndex("r_knee")], -2.0, kAx12StepRad / 2);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::vector<double> Fields(const std::string& line) {
  std::vector<double> v;
  std::istringstream in(line.substr(line.find('=') + 1));
  for (double x; in >> x;) v.push_back(x);
  return v;
}

TEST(KeyframeExport, MtnFileFollowsTheRoboPlusLayout) {
  simloid::Setup s = SineSetup(1);
  auto genome = Genome(31, 5, -1.2);
  const double period = SinePeriodSeconds(s, genome);
  auto motion = RecordOneSinePeriod(s, genome);
  ASSERT_TRUE(motion.ok());
  const size_t n = motion->keyframes.size();
  ASSERT_GT(n, 7u) << "the test wants a loop spanning several pages";

  MtnOptions mtn;
  mtn.intro_seconds = 1.0;
  auto file = FormatMtn(*motion, BioloidServos(), mtn);
  ASSERT_TRUE(file.ok()) << file.error().message;
  auto lines = Lines(file->text);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[0], "type=motion");
  EXPECT_EQ(lines[1], "version=1.00");
  auto enable = Fields(lines[2]);
  ASSERT_EQ(enable.size(), 26u);
  for (int id = 0; id < 26; ++id) EXPECT_EQ(enable[id], id >= 1 && id <= 19 ? 1 : 0) << id;

  // Pages: 255 blocks; steps <= 7 per page; a chain 1 -> 2 -> ... with the loop pointing back.
  int pages = 0, steps = 0, loop_first = 0;
  std::vector<int> next, steps_on_page;
  std::vector<std::vector<double>> step_fields;
  for (const std::string& l : lines) {
    if (l == "page_begin") {
      ++pages;
      steps_on_page.push_back(0);
    } else if (l.rfind("name=simloid loop", 0) == 0) {
      loop_first = pages;
    } else if (l.rfind("compliance=", 0) == 0) {
      EXPECT_EQ(Fields(l).size(), 26u);
    } else if (l.rfind("play_param=", 0) == 0) {
      auto p = Fields(l);
      ASSERT_EQ(p.size(), 5u);
      next.push_back(static_cast<int>(p[0]));
    } else if (l.rfind("step=", 0) == 0) {
      auto f = Fields(l);
      ASSERT_EQ(f.size(), 28u) << l;
      ++steps;
      ++steps_on_page.back();
      step_fields.push_back(f);
    }
  }
  EXPECT_EQ(pages, 255);
  EXPECT_EQ(steps, static_cast<int>(1 + n));  // intro + one loop
  for (int c : steps_on_page) EXPECT_LE(c, 7);
  ASSERT_GT(loop_first, 1);
  EXPECT_EQ(next[0], 2);  // intro page -> first loop page
  EXPECT_EQ(next[file->pages_used - 1], loop_first);
  for (int p = file->pages_used; p < 255; ++p) EXPECT_EQ(next[p], 0);

  // Times in 0.008 s units within 0.072..2.04 s; a loop takes one period (cumulative rounding).
  double loop_seconds = 0;
  for (size_t k = 0; k < step_fields.size(); ++k) {
    const double time = step_fields[k][27];
    EXPECT_EQ(step_fields[k][26], 0.0);  // pause
    EXPECT_NEAR(time / 0.008, std::round(time / 0.008), 1e-6);
    EXPECT_GE(time, 0.072 - 1e-9);
    EXPECT_LE(time, 2.04 + 1e-9);
    if (k > 0) loop_seconds += time;
    for (int id = 0; id < 26; ++id) {
      EXPECT_GE(step_fields[k][id], 0);
      EXPECT_LE(step_fields[k][id], 1023);
      if (id == 0 || id > 19) {
        EXPECT_EQ(step_fields[k][id], 512);
      }
    }
  }
  EXPECT_NEAR(step_fields[0][27], 1.0, 0.004);
  EXPECT_NEAR(loop_seconds, period, 0.008);

  // Units: right servos count with the simulator's angle, left ones against it, so the mirror
  // pose (equal angles) is u_l + u_r = 1024; the waist (ID 19) counts with the angle.
  const auto& kf = motion->keyframes[0];
  const auto& first = step_fields[0];
  for (const std::string joint : {"knee", "hip_pitch", "shoulder_roll"}) {
    const int r = ServoIndex("r_" + joint), l = ServoIndex("l_" + joint);
    EXPECT_EQ(first[r + 1], AngleToAx12Units(kf.angles_rad[r]));
    EXPECT_EQ(first[l + 1], AngleToAx12Units(-kf.angles_rad[l]));
  }
  EXPECT_EQ(first[19], AngleToAx12Units(kf.angles_rad[18]));
}

TEST(KeyframeExport, MtnInvertedServoAndClampedTimes) {
  simloid::Setup s = SineSetup(1);
  auto genome = Genome(31, 6, 0.0);
  auto make = [&] { return CreateController(s, BioloidServos(), genome); };
  RecordOptions options;
  options.hz = 50;  // 0.02 s steps: shorter than RoboPlus's 0.072 s minimum
  options.seconds = 1;
  auto motion = RecordKeyframes(make, BioloidServos(), options);
  ASSERT_TRUE(motion.ok());
  MtnOptions mtn;
  mtn.directions = DefaultMtnDirections(BioloidServos());
  mtn.directions[ServoIndex("waist")] = -1;
  auto file = FormatMtn(*motion, BioloidServos(), mtn);
  ASSERT_TRUE(file.ok());
  EXPECT_FALSE(file->warnings.empty());
  EXPECT_EQ(file->steps, 51);
  EXPECT_EQ(file->pages_used, 8);  // ceil(51 / 7)
  for (const std::string& l : Lines(file->text)) {
    if (l.rfind("step=", 0) != 0) continue;
    EXPECT_GE(Fields(l)[27], 0.072 - 1e-9);
  }
  auto first_step = Lines(file->text);
  for (const std::string& l : first_step) {
    if (l.rfind("step=", 0) != 0) continue;
    EXPECT_EQ(Fields(l)[19], AngleToAx12Units(-motion->keyframes[0].angles_rad[18]));
    break;
  }
}

TEST(KeyframeExport, MtnRejectsMotionsThatDoNotFit) {
  simloid::Setup s = SineSetup(1);
  auto genome = Genome(31, 7, 0.0);
  auto make = [&] { return CreateController(s, BioloidServos(), genome); };
  RecordOptions options;
  options.hz = 100;
  options.seconds = 20;  // 2001 steps > 255 * 7
  auto motion = RecordKeyframes(make, BioloidServos(), options);
  ASSERT_TRUE(motion.ok());
  auto file = FormatMtn(*motion, BioloidServos(), MtnOptions{});
  ASSERT_FALSE(file.ok());
  EXPECT_NE(file.error().message.find("255"), std::string::npos) << file.error().message;
}

}  // namespace
}  // namespace simloid
