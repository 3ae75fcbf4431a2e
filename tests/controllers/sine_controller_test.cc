// Sine Nx (§4.2): frequency mapping, incremental lifting (§4.2.3.2), symmetry (§4.2.2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "common/setup_loader.h"
#include "tests/controllers/bioloid_servos.h"
#include "tests/controllers/test_setups.h"
#include "worker/controllers/controller_registry.h"
#include "worker/controllers/sine_controller.h"

namespace simloid {
namespace {
using testing::SineSetup;

using testing::BioloidServos;
using testing::ServoIndex;
constexpr double kPi = std::numbers::pi;

std::vector<double> RandomGenome(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::vector<double> g(n);
  for (double& x : g) x = u(rng);
  return g;
}

std::vector<double> Targets(Controller& c, double t) {
  std::vector<double> targets(BioloidServos().size(), 0.0);
  ControllerInputs in;
  in.time = t;
  c.Compute(in, targets);
  return targets;
}

TEST(SineController, FrequencyGeneMapsLogarithmicallyOntoTheRange) {
  const SineParams& p = SineSetup(1, true).controller().sine();
  EXPECT_NEAR(SineFrequencyHz(p, -kPi), 0.3, 1e-12);
  EXPECT_NEAR(SineFrequencyHz(p, kPi), 10.0, 1e-12);
  EXPECT_NEAR(SineFrequencyHz(p, 0.0), std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(SineFrequencyHz(p, 99.0), 10.0, 1e-12);  // clamped
  EXPECT_LT(SineFrequencyHz(p, -1.0), SineFrequencyHz(p, -0.9));
}

TEST(SineController, FollowsThePartialFourierSeries) {
  // One joint, full layout: alpha(t) = a0 + a1 sin(tp + b1) + a2 sin(2 tp + b2).
  simloid::Setup s = SineSetup(2, false);
  std::vector<std::string> names = {"j"};
  std::vector<double> genome = {0.0, 0.1, 0.5, 0.2, -0.3, 1.0};
  auto c = CreateController(s, names, genome);
  ASSERT_TRUE(c.ok()) << c.error().message;
  const double f = SineFrequencyHz(s.controller().sine(), 0.0);
  for (double t : {0.0, 0.1, 0.37, 2.5}) {
    std::vector<double> target(1);
    ControllerInputs in;
    in.time = t;
    (*c)->Compute(in, target);
    const double tp = t * f * 2 * kPi;
    EXPECT_NEAR(target[0], 0.1 + 0.5 * std::sin(tp + 0.2) + (-0.3) * std::sin(2 * tp + 1.0), 1e-12);
  }
}

// Bitwise: the lifted genome must not change a single bit of any target.
void ExpectLiftIsExact(uint32_t from, uint32_t to, bool symmetric) {
  simloid::Setup low = SineSetup(from, symmetric), high = SineSetup(to, symmetric);
  auto genome = RandomGenome(DescribeGenome(low, BioloidServos())->size(), 7 + from);
  auto lifted = LiftGenome(high, from, genome, BioloidServos());
  ASSERT_TRUE(lifted.ok()) << lifted.error().message;
  ASSERT_EQ(lifted->size(), DescribeGenome(high, BioloidServos())->size());
  auto a = CreateController(low, BioloidServos(), genome);
  auto b = CreateController(high, BioloidServos(), *lifted);
  ASSERT_TRUE(a.ok() && b.ok());
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 0.0137;
    auto ta = Targets(**a, t), tb = Targets(**b, t);
    ASSERT_EQ(0, std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(double)))
        << "N=" << from << " -> " << to << " differs at t=" << t;
  }
}

TEST(SineController, LiftedGenomeGivesBitIdenticalTargets) {
  for (uint32_t n = 0; n < 5; ++n) {
    ExpectLiftIsExact(n, n + 1, true);
    ExpectLiftIsExact(n, n + 1, false);
  }
  ExpectLiftIsExact(1, 3, true);
}

TEST(SineController, LiftInsertsZerosPerJoint) {
  std::vector<std::string> names = {"j", "k"};
  simloid::Setup to = SineSetup(2, false);
  std::vector<double> n1 = {0.5, 1, 2, 3, 4, 5, 6};  // f, j: a0 a1 b1, k: a0 a1 b1
  auto lifted = LiftGenome(to, 1, n1, names);
  ASSERT_TRUE(lifted.ok());
  EXPECT_EQ(*lifted, (std::vector<double>{0.5, 1, 2, 3, 0, 0, 4, 5, 6, 0, 0}));
}

TEST(SineController, LiftRejectsWrongSizesAndFewerHarmonics) {
  auto genome = RandomGenome(31, 1);
  EXPECT_FALSE(LiftGenome(SineSetup(2, true), 2, genome, BioloidServos()).ok());  // 31 != 51
  EXPECT_FALSE(LiftGenome(SineSetup(1, true), 2, RandomGenome(51, 1), BioloidServos()).ok());
  // An N2 file lifted with from_harmonics left at 1: the message says what the file holds.
  auto unlifted = LiftGenome(SineSetup(2, true), 1, RandomGenome(51, 1), BioloidServos());
  ASSERT_FALSE(unlifted.ok());
  EXPECT_NE(unlifted.error().message.find(
                "expected 31 genes, got 51 (51 genes are 2 harmonics: set from_harmonics: 2)"),
            std::string::npos)
      << unlifted.error().message;
  // Other controllers: identity when the size fits, else an error.
  simloid::Setup neural = DefaultSetup();
  neural.mutable_controller()->set_type("neural_oscillator");
  auto same = LiftGenome(neural, 0, RandomGenome(61, 2), BioloidServos());
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(*same, RandomGenome(61, 2));
  EXPECT_FALSE(LiftGenome(neural, 0, RandomGenome(34, 2), BioloidServos()).ok());
}

// Symmetric N = 1: right(t) = left(t + T/2), a half-period shift, for every pair; the waist
// keeps its own function.
TEST(SineController, SymmetricN1PairsAreHalfPeriodShifted) {
  simloid::Setup s = SineSetup(1, true);
  auto genome = RandomGenome(31, 3);
  auto c = CreateController(s, BioloidServos(), genome);
  ASSERT_TRUE(c.ok());
  const double period = 1.0 / SineFrequencyHz(s.controller().sine(), genome[0]);
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.031;
    auto now = Targets(**c, t), later = Targets(**c, t + period / 2);
    for (const std::string joint : {"shoulder_pitch", "shoulder_roll", "elbow", "hip_yaw",
                                    "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"}) {
      EXPECT_NEAR(now[ServoIndex("r_" + joint)], later[ServoIndex("l_" + joint)], 1e-9)
          << joint << " t=" << t;
    }
  }
  // Equal angles are mirror-image poses in the simulator, so at the offset the pose is mirrored.
  const double* a0_hip_pitch = &genome[1 + 5 * 3];
  EXPECT_EQ(Targets(**c, 0)[ServoIndex("l_hip_pitch")],
            a0_hip_pitch[0] + a0_hip_pitch[1] * std::sin(a0_hip_pitch[2]));
}

// For every N the thesis's rule (eq. 4.5, 4.6: same amplitudes, phases + pi) mirrors each
// trajectory about its offset: right(t) - a0 = -(left(t) - a0). For N >= 2 it is not a
// half-period shift (even harmonics would need + 2 pi): this test pins down both facts.
TEST(SineController, SymmetricPairsMirrorAboutTheOffsetForEveryN) {
  for (uint32_t n = 1; n <= 3; ++n) {
    simloid::Setup s = SineSetup(n, true);
    auto genome = RandomGenome(DescribeGenome(s, BioloidServos())->size(), 11 + n);
    auto c = CreateController(s, BioloidServos(), genome);
    ASSERT_TRUE(c.ok());
    const double period = 1.0 / SineFrequencyHz(s.controller().sine(), genome[0]);
    const size_t stride = 1 + 2 * n;
    const double a0_knee = genome[1 + 6 * stride];  // knee is the 7th function
    double worst_shift = 0;
    for (int k = 0; k < 300; ++k) {
      const double t = k * 0.0173;
      auto now = Targets(**c, t), later = Targets(**c, t + period / 2);
      const double left = now[ServoIndex("l_knee")], right = now[ServoIndex("r_knee")];
      EXPECT_NEAR(right - a0_knee, -(left - a0_knee), 1e-12) << "N=" << n << " t=" << t;
      worst_shift = std::max(worst_shift, std::abs(right - later[ServoIndex("l_knee")]));
    }
    if (n == 1) {
      EXPECT_LT(worst_shift, 1e-9);
    } else {
      EXPECT_GT(worst_shift, 1e-3) << "N=" << n << " unexpectedly a half-period shift";
    }
  }
}

// half_period_mirror follows the thesis's motivation instead of its equation: for every N the
// right servo plays the left one's function half a period later, and the left side's targets
// (the primary of each pair) keep the bits they have without the option.
TEST(SineController, HalfPeriodMirrorShiftsEveryHarmonicByHalfAPeriod) {
  for (uint32_t n = 1; n <= 3; ++n) {
    simloid::Setup thesis = SineSetup(n, true), shifted = SineSetup(n, true);
    shifted.mutable_controller()->mutable_sine()->set_half_period_mirror(true);
    auto genome = RandomGenome(DescribeGenome(shifted, BioloidServos())->size(), 21 + n);
    ASSERT_EQ(genome.size(), DescribeGenome(thesis, BioloidServos())->size());
    auto c = CreateController(shifted, BioloidServos(), genome);
    auto e = CreateController(thesis, BioloidServos(), genome);
    ASSERT_TRUE(c.ok() && e.ok());
    const double period = 1.0 / SineFrequencyHz(shifted.controller().sine(), genome[0]);
    for (int k = 0; k < 200; ++k) {
      const double t = k * 0.029;
      auto now = Targets(**c, t), later = Targets(**c, t + period / 2), eq46 = Targets(**e, t);
      for (const std::string joint :
           {"shoulder_pitch", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"}) {
        EXPECT_NEAR(now[ServoIndex("r_" + joint)], later[ServoIndex("l_" + joint)], 1e-9)
            << "N=" << n << " " << joint << " t=" << t;
        EXPECT_EQ(now[ServoIndex("l_" + joint)], eq46[ServoIndex("l_" + joint)]);
      }
    }
  }
  // It says how a symmetric pair's right servo moves, so without pairs it is refused.
  auto bad = LoadSetup(
      {"", {"controller.sine.symmetric=false", "controller.sine.half_period_mirror=true"}});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("controller.sine.half_period_mirror: expected false unless"),
            std::string::npos)
      << bad.error().message;
}

// ramp_seconds: the walk starts from the offsets (a0) and grows by smoothstep; from the end of
// the ramp on every bit is the unramped gait's, so the init phase blends into the mean pose.
TEST(SineController, RampGrowsTheOscillationFromTheOffsets) {
  simloid::Setup plain = SineSetup(2, true), ramped = SineSetup(2, true);
  ramped.mutable_controller()->mutable_sine()->set_ramp_seconds(2.0);
  auto genome = RandomGenome(DescribeGenome(ramped, BioloidServos())->size(), 7);
  auto r = CreateController(ramped, BioloidServos(), genome);
  auto p = CreateController(plain, BioloidServos(), genome);
  ASSERT_TRUE(r.ok() && p.ok());
  auto offsets = genome;  // the same genome with every amplitude 0: a0 alone
  for (size_t f = 0; f * 5 + 1 < offsets.size(); ++f)
    for (size_t k : {2u, 4u}) offsets[1 + f * 5 + k - 1] = 0.0;
  auto still = CreateController(plain, BioloidServos(), offsets);
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(Targets(**r, 0.0), Targets(**still, 0.0));
  // Halfway (smoothstep 0.5) the targets are halfway between the offsets and the gait.
  const auto half = Targets(**r, 1.0), mean = Targets(**still, 1.0), full = Targets(**p, 1.0);
  for (size_t i = 0; i < half.size(); ++i)
    EXPECT_NEAR(half[i], mean[i] + 0.5 * (full[i] - mean[i]), 1e-12) << i;
  for (double t : {2.0, 2.37, 9.5}) EXPECT_EQ(Targets(**r, t), Targets(**p, t)) << t;
}

// start_phase: the whole pattern shifted in time, mirror included: at t the targets are the
// unshifted pattern's at t + phase / frequency (equal up to rounding, since the phase is added
// in cycles), and a phase of 1 is a whole cycle.
TEST(SineController, StartPhaseShiftsThePatternInTime) {
  simloid::Setup plain = SineSetup(2, true), shifted = SineSetup(2, true);
  plain.mutable_controller()->mutable_sine()->set_half_period_mirror(true);
  shifted.mutable_controller()->mutable_sine()->set_half_period_mirror(true);
  shifted.mutable_controller()->mutable_sine()->set_start_phase(0.3);
  auto genome = RandomGenome(DescribeGenome(shifted, BioloidServos())->size(), 11);
  genome[0] = 0.4;  // frequency gene
  auto s = CreateController(shifted, BioloidServos(), genome);
  auto p = CreateController(plain, BioloidServos(), genome);
  ASSERT_TRUE(s.ok() && p.ok());
  const double f = SineFrequencyHz(plain.controller().sine(), genome[0]);
  for (double t : {0.0, 0.13, 1.7}) {
    const auto a = Targets(**s, t), b = Targets(**p, t + 0.3 / f);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-9) << t << " " << i;
    EXPECT_NE(a, Targets(**p, t)) << t;
  }
  shifted.mutable_controller()->mutable_sine()->set_start_phase(1.0);
  auto whole = CreateController(shifted, BioloidServos(), genome);
  ASSERT_TRUE(whole.ok());
  const auto a = Targets(**whole, 0.5), b = Targets(**p, 0.5);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-9) << i;
}

std::vector<double> TargetsAt(Controller& c, double t, double heading) {
  std::vector<double> targets(BioloidServos().size(), 0.0);
  ControllerInputs in;
  in.time = t;
  in.heading_rad = heading;
  c.Compute(in, targets);
  return targets;
}

simloid::Setup SteeredSetup(std::initializer_list<const char*> functions) {
  simloid::Setup s = SineSetup(2, true);
  s.mutable_controller()->mutable_sine()->set_half_period_mirror(true);
  for (const char* f : functions) s.mutable_controller()->mutable_sine()->add_steer(f);
  return s;
}

TEST(SineController, SteerGenesFollowThePatternsInSetupOrder) {
  auto layout = DescribeGenome(SteeredSetup({"hip_pitch", "waist"}), BioloidServos());
  ASSERT_TRUE(layout.ok());
  ASSERT_EQ(layout->size(), 51u + 6u);
  const std::vector<std::string> expected = {"steer.hip_pitch.c", "steer.hip_pitch.a",
                                             "steer.hip_pitch.b", "steer.waist.c",
                                             "steer.waist.a",     "steer.waist.b"};
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ((*layout)[51 + i].name, expected[i]);
}

// The term on the left servo is e * (c + a sin(tp) + b cos(tp)); the right one gets its mirror
// image half a period later, e * (-c + a sin(tp) + b cos(tp)), so the two turn the same way.
TEST(SineController, SteeringAddsTheHeadingTermMirroredOnTheRight) {
  simloid::Setup s = SteeredSetup({"hip_yaw"});
  auto genome = RandomGenome(51 + 3, 5);
  genome[0] = 0.4;
  const double c = 0.3, a = -0.7, b = 1.1;
  genome[51] = c, genome[52] = a, genome[53] = b;
  auto steered = CreateController(s, BioloidServos(), genome);
  ASSERT_TRUE(steered.ok()) << steered.error().message;
  const double tp_per_s = SineFrequencyHz(s.controller().sine(), genome[0]) * 2 * kPi;
  const int left = ServoIndex("l_hip_yaw"), right = ServoIndex("r_hip_yaw");
  for (double t : {0.0, 0.37, 2.1}) {
    const auto level = TargetsAt(**steered, t, 0.0);
    const double e = 0.2;
    const auto turned = TargetsAt(**steered, t, e);
    const double tp = t * tp_per_s;
    EXPECT_NEAR(turned[left] - level[left], e * (c + a * std::sin(tp) + b * std::cos(tp)), 1e-12);
    EXPECT_NEAR(turned[right] - level[right], e * (-c + a * std::sin(tp) + b * std::cos(tp)),
                1e-12);
    for (size_t i = 0; i < level.size(); ++i) {
      if (static_cast<int>(i) != left && static_cast<int>(i) != right) {
        EXPECT_EQ(turned[i], level[i]) << i;
      }
    }
    // Past 0.5 rad the correction holds.
    EXPECT_EQ(TargetsAt(**steered, t, 2.0), TargetsAt(**steered, t, 0.5));
    EXPECT_EQ(TargetsAt(**steered, t, -2.0), TargetsAt(**steered, t, -0.5));
  }
}

// Steering genes at zero play the open-loop gait's bits whatever the heading, and lifting an
// open-loop genome (no steer genes) into a steered setup appends exactly those zeros.
TEST(SineController, ZeroSteeringAndLiftedOpenLoopGenomesKeepTheBits) {
  simloid::Setup open_loop = SineSetup(2, true), steered = SteeredSetup({"hip_pitch", "hip_roll"});
  open_loop.mutable_controller()->mutable_sine()->set_half_period_mirror(true);
  const auto genome = RandomGenome(51, 9);
  auto lifted = LiftGenome(steered, 2, genome, BioloidServos());
  ASSERT_TRUE(lifted.ok()) << lifted.error().message;
  std::vector<double> expected = genome;
  expected.resize(57, 0.0);
  EXPECT_EQ(*lifted, expected);
  // A genome that already has its steer genes keeps them.
  std::vector<double> full = RandomGenome(57, 10);
  auto kept = LiftGenome(steered, 2, full, BioloidServos());
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(*kept, full);
  auto o = CreateController(open_loop, BioloidServos(), genome);
  auto z = CreateController(steered, BioloidServos(), *lifted);
  ASSERT_TRUE(o.ok() && z.ok());
  for (double t : {0.0, 0.5, 3.3}) {
    const auto a = Targets(**o, t), b = TargetsAt(**z, t, 0.3);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i)
      EXPECT_EQ(std::memcmp(&a[i], &b[i], sizeof(double)), 0) << t << " " << i;
  }
}

TEST(SineController, SteerNamesThatAreNoFunctionAreRefusedByName) {
  auto unknown = DescribeGenome(SteeredSetup({"l_hip_yaw"}), BioloidServos());
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find(
                "controller.sine.steer: 'l_hip_yaw' is not a joint function of this symmetric "
                "controller (expected one of: shoulder_pitch,"),
            std::string::npos)
      << unknown.error().message;
  auto twice = CreateController(SteeredSetup({"knee", "knee"}), BioloidServos(),
                                std::vector<double>(57, 0.0));
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("'knee' is named twice"), std::string::npos);
  // Without symmetry every servo is its own function, and a side-prefixed name is one.
  simloid::Setup single = SineSetup(1, false);
  single.mutable_controller()->mutable_sine()->add_steer("l_hip_yaw");
  auto layout = DescribeGenome(single, BioloidServos());
  ASSERT_TRUE(layout.ok()) << layout.error().message;
  EXPECT_EQ(layout->back().name, "steer.l_hip_yaw.b");
}

TEST(SineController, WaistHasItsOwnFunction) {
  simloid::Setup s = SineSetup(1, true);
  std::vector<double> genome(31, 0.0);
  genome[28] = 0.25;  // waist.a0
  auto c = CreateController(s, BioloidServos(), genome);
  auto t = Targets(**c, 1.0);
  for (size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i], i == 18 ? 0.25 : 0.0) << i;
}

}  // namespace
}  // namespace simloid
