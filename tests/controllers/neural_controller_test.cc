// Neural oscillator (§4.3): the SO(2) net's period, harmonic synchronization (figure 4.14),
// the update schedule, impulse coupling and the symmetric layout (§4.3.4).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/setup_loader.h"
#include "tests/controllers/bioloid_servos.h"
#include "worker/controllers/controller_registry.h"

namespace simloid {
namespace {

using testing::BioloidServos;
using testing::ServoIndex;

Setup NeuralSetup(bool symmetric) {
  simloid::Setup s = DefaultSetup();
  s.mutable_controller()->set_type("neural_oscillator");
  auto* n = s.mutable_controller()->mutable_neural();
  n->set_symmetric(symmetric);
  n->set_update_hz(20);
  n->set_output_scale_rad(1.0);
  n->set_coupling(NeuralParams::NONE);
  return s;
}

// SO(2) weights alpha * [[cos phi, sin phi], [-sin phi, cos phi]] and one probe output that
// reads tanh(a1) directly.
std::vector<double> So2Probe(double alpha, double phi) {
  return {alpha * std::cos(phi),
          alpha * std::sin(phi),
          -alpha * std::sin(phi),
          alpha * std::cos(phi),
          1.0,
          0.0,
          0.0};
}

// tanh(a1) after each of `updates` net updates (index 0 = the initial state).
std::vector<double> RunNet(const Setup& setup, const std::vector<double>& genome, int updates) {
  std::vector<std::string> names = {"probe"};
  auto c = CreateController(setup, names, genome);
  EXPECT_TRUE(c.ok()) << c.error().message;
  std::vector<double> out;
  const double period = (*c)->update_period_seconds();
  for (int k = 0; k <= updates; ++k) {
    std::vector<double> target(1);
    ControllerInputs in;
    in.time = k * period;
    (*c)->Compute(in, target);
    out.push_back(target[0]);
  }
  return out;
}

// Periods per 100 updates in [begin, end), from the mean spacing of upward zero crossings.
double PeriodsPer100(const std::vector<double>& x, int begin, int end) {
  std::vector<double> up;
  for (int k = begin + 1; k < end; ++k)
    if (x[k - 1] < 0 && x[k] >= 0) up.push_back(k - 1 + (-x[k - 1]) / (x[k] - x[k - 1]));
  if (up.size() < 2) return 0;
  return 100.0 * (up.size() - 1) / (up.back() - up.front());
}

TEST(NeuralController, UpdatesAtTheNetRateInSimulatedTime) {
  simloid::Setup s = NeuralSetup(false);
  auto c = CreateController(s, BioloidServos(), std::vector<double>(61, 0.0));
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ((*c)->update_period_seconds(), 0.05);
  s.mutable_controller()->mutable_neural()->set_update_hz(50);
  EXPECT_DOUBLE_EQ((*CreateController(s, BioloidServos(), std::vector<double>(61, 0.0)))
                       ->update_period_seconds(),
                   0.02);
}

TEST(NeuralController, StartsFromTheThesisActivation) {
  // a(0) = (0.01, 0): the first targets are w1 * tanh(0.01) + theta.
  simloid::Setup s = NeuralSetup(false);
  std::vector<double> g = So2Probe(1.1, 0.5);
  g[6] = 0.3;  // theta
  auto x = RunNet(s, g, 1);
  EXPECT_DOUBLE_EQ(x[0], std::tanh(0.01) + 0.3);
  // One update later: a1 = w11 tanh(0.01) + w12 tanh(0).
  EXPECT_DOUBLE_EQ(x[1], std::tanh(g[0] * std::tanh(0.01)) + 0.3);
}

TEST(NeuralController, So2NetRunsAtAboutEightPeriodsPer100Updates) {
  auto x = RunNet(NeuralSetup(false), So2Probe(1.1, 0.5), 600);
  const double rate = PeriodsPer100(x, 100, 600);
  EXPECT_NEAR(rate, 8.0, 0.25) << rate;
}

TEST(NeuralController, HarmonicCouplingLocksToTheExternalFrequency) {
  // Figure 4.14: external sine of 5 periods per 100 updates, w_1s = 0.2.
  simloid::Setup s = NeuralSetup(false);
  auto* n = s.mutable_controller()->mutable_neural();
  n->set_coupling(NeuralParams::HARMONIC);
  n->set_coupling_weight(0.2);
  n->set_coupling_periods_per_update(0.05);
  auto x = RunNet(s, So2Probe(1.1, 0.5), 600);
  EXPECT_NEAR(PeriodsPer100(x, 200, 600), 5.0, 0.05);
  // Without the coupling weight the same setup keeps its own rhythm: the lock is the input's.
  n->set_coupling_weight(0.0);
  EXPECT_NEAR(PeriodsPer100(RunNet(s, So2Probe(1.1, 0.5), 600), 200, 600), 8.0, 0.25);
}

TEST(NeuralController, FootContactSendsOneImpulsePerTouchDown) {
  simloid::Setup s = NeuralSetup(false);
  auto* n = s.mutable_controller()->mutable_neural();
  n->set_coupling(NeuralParams::FOOT_CONTACT);
  n->set_coupling_weight(1.0);
  // A damped net (alpha 0.9, figure 4.16); two probes read tanh(a1) and tanh(a2), so the net's
  // state can be read back from the targets.
  std::vector<std::string> names = {"probe1", "probe2"};
  std::vector<double> g = So2Probe(0.9, 0.5);
  g.insert(g.end(), {0.0, 1.0, 0.0});
  auto c = CreateController(s, names, g);
  ASSERT_TRUE(c.ok()) << c.error().message;
  std::vector<double> out(2);
  double a1 = 0.01, a2 = 0;  // the model's own state, stepped beside the controller
  auto model_update = [&](double input) {
    const double t1 = std::tanh(a1), t2 = std::tanh(a2);
    a1 = g[0] * t1 + g[1] * t2 + 1.0 * input;
    a2 = g[2] * t1 + g[3] * t2;
  };
  auto step = [&](int k, bool left, bool right) {
    ControllerInputs in;
    in.time = k * 0.05;
    in.left_foot_contact = left;
    in.right_foot_contact = right;
    (*c)->Compute(in, out);
  };
  const bool contacts[8][2] = {{true, false}, {false, false}, {true, false}, {true, false},
                               {true, true},  {false, false}, {false, true}, {false, true}};
  // Rising edges of either foot; feet down at the first call do not count.
  const double impulses[8] = {0, 0, 1, 0, 1, 0, 1, 0};
  for (int k = 0; k < 8; ++k) {
    if (k > 0) model_update(impulses[k]);
    step(k, contacts[k][0], contacts[k][1]);
    EXPECT_NEAR(out[0], std::tanh(a1), 1e-12) << "update " << k;
    EXPECT_NEAR(out[1], std::tanh(a2), 1e-12) << "update " << k;
  }
}

TEST(NeuralController, SymmetricPairsMirrorAboutTheirOffset) {
  // theta_k = theta_j, w_ki = -w_ji: right(t) - theta = -(left(t) - theta), exactly, for every
  // pair and every time; the waist has its own weights.
  simloid::Setup s = NeuralSetup(true);
  s.mutable_controller()->mutable_neural()->set_output_scale_rad(0.7);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> g(34);
  for (double& x : g) x = u(rng);
  g[0] = 1.1, g[1] = 0.7, g[2] = -0.7, g[3] = 1.1;
  auto c = CreateController(s, BioloidServos(), g);
  ASSERT_TRUE(c.ok()) << c.error().message;
  const char* joints[9] = {"shoulder_pitch", "shoulder_roll", "elbow",
                           "hip_yaw",        "hip_roll",      "hip_pitch",
                           "knee",           "ankle_pitch",   "ankle_roll"};
  std::vector<double> t(19);
  for (int k = 0; k < 300; ++k) {
    ControllerInputs in;
    in.time = k * 0.05;
    (*c)->Compute(in, t);
    for (int j = 0; j < 9; ++j) {
      const double theta = 0.7 * g[4 + 3 * j + 2];
      const double left = t[ServoIndex(std::string("l_") + joints[j])];
      const double right = t[ServoIndex(std::string("r_") + joints[j])];
      EXPECT_NEAR(right - theta, -(left - theta), 1e-12) << joints[j] << " update " << k;
    }
  }
}

TEST(NeuralController, SymmetricMirrorIsAboutAHalfPeriodShiftOnTheSo2Attractor) {
  // The net map a -> W tanh(a) is odd, so the mirrored output is the output of the trajectory
  // -a(t); on the SO(2) quasi-attractor that is close to a half period later, but not exactly
  // (the attractor is quasi-periodic): a loose check, the exact relation is tested above.
  simloid::Setup s = NeuralSetup(true);
  std::vector<double> g(34, 0.0);
  std::vector<double> so2 = So2Probe(1.1, 0.5);
  std::copy(so2.begin(), so2.begin() + 4, g.begin());
  g[4 + 3 * 6] = 1.0;  // knee.w1
  auto c = CreateController(s, BioloidServos(), g);
  std::vector<std::vector<double>> x;
  for (int k = 0; k <= 400; ++k) {
    std::vector<double> t(19);
    ControllerInputs in;
    in.time = k * 0.05;
    (*c)->Compute(in, t);
    x.push_back(t);
  }
  // ~12.58 updates per period: compare right(k) with left(k + 6.29) interpolated.
  double worst = 0;
  for (int k = 200; k < 380; ++k) {
    const double shifted = k + 12.58 / 2;
    const int i = static_cast<int>(shifted);
    const double f = shifted - i;
    const double left = x[i][ServoIndex("l_knee")] * (1 - f) + x[i + 1][ServoIndex("l_knee")] * f;
    worst = std::max(worst, std::abs(x[k][ServoIndex("r_knee")] - left));
  }
  EXPECT_LT(worst, 0.2);
}

TEST(NeuralController, RejectsNonFiniteGenes) {
  std::vector<double> g(61, 0.0);
  g[7] = std::nan("");
  EXPECT_FALSE(CreateController(NeuralSetup(false), BioloidServos(), g).ok());
}

}  // namespace
}  // namespace simloid
