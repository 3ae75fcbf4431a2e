// Contact creep regression tests (issue 32 item 1): a lone sole-sized box and a lone Bioloid foot
// on the floor, pushed below the friction limit, must hold still; pushed above it they must slide
// as Coulomb friction says; the standing robot's loaded soles must not sink a millimetre. All of
// it runs through World's own collision callback and the setup's floor surface
// (common/default_setup.pbtxt: pyramid friction, mu 1, soft ERP 0.3, soft CFM 1e-4, 0.5 mm
// surface layer, 4 contacts per pair), so a change there that lets soles creep fails here.
// Each box test runs at the 0.01 s and 0.02 s steps the setups use. The figures are printed and
// recorded as test properties; docs/results/2026-12-contact-exploits.md quotes them.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "common/setup_loader.h"
#include "worker/sim/world.h"

namespace simloid::sim {
namespace {

const std::string kData = std::string(SIMLOID_SOURCE_DIR) + "/tests/sim/data/";
const std::string kBioloid = std::string(SIMLOID_SOURCE_DIR) + "/worker/models/bioloid.urdf";
constexpr double kPi = std::numbers::pi;
constexpr double kBoxMass = 0.3;                      // kg, sole_box.urdf
constexpr double kBoxHalfX = 0.05, kBoxHalfY = 0.03;  // m
// Long enough for a creep of 0.1 mm/s to show as 1 mm.
constexpr double kHoldSeconds = 10;
// The box starts touching the plane and sinks into the soft contact first; pushes start after.
constexpr double kSettleSeconds = 0.5;

Setup WithStep(double step) {
  Setup s = DefaultSetup();
  s.mutable_simulation()->set_step_seconds(step);
  return s;
}

std::unique_ptr<World> MakeRig(const Setup& setup, const std::string& urdf) {
  auto model = LoadRobotModel(urdf);
  EXPECT_TRUE(model.ok()) << (model.ok() ? "" : model.error().message);
  if (!model.ok()) return nullptr;
  auto w = World::Create(setup, *model, 1);
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message);
  return w.ok() ? std::move(*w) : nullptr;
}

double Yaw(const Eigen::Isometry3d& pose) {
  return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
}

struct Motion {
  double max_shift_mm = 0;  // largest horizontal distance from the start, over the run
  double end_shift_mm = 0;  // at the end
  double max_yaw_deg = 0;   // largest |rotation about z| from the start
  double end_x = 0;         // m, displacement along x at the end (the slide test)
  // After the first second: a creep keeps growing past it, the contact's give does not.
  double shift_at_1s_mm = 0, yaw_at_1s_deg = 0;
};

// Settles the rig's link 0, then applies load(t) (force, torque; t from the push's start) every
// step of `step` seconds for `seconds` and reports how far the link moved.
using Load = std::function<std::pair<Eigen::Vector3d, Eigen::Vector3d>(double t)>;
Motion Push(World& w, double step, double seconds, const Load& load) {
  for (long i = 0; i < std::lround(kSettleSeconds / step); ++i) w.Step();
  const Eigen::Isometry3d start = w.link_pose(0);
  const double yaw0 = Yaw(start);
  Motion m;
  const long steps = std::lround(seconds / step);
  for (long i = 0; i < steps; ++i) {
    const auto [force, torque] = load(static_cast<double>(i) * step);
    w.AddLinkForce(0, force, torque);
    w.Step();
    const Eigen::Isometry3d p = w.link_pose(0);
    const Eigen::Vector3d d = p.translation() - start.translation();
    m.max_shift_mm = std::max(m.max_shift_mm, 1e3 * d.head<2>().norm());
    double dyaw = std::remainder(Yaw(p) - yaw0, 2 * kPi);
    m.max_yaw_deg = std::max(m.max_yaw_deg, std::abs(dyaw) * 180 / kPi);
    m.end_shift_mm = 1e3 * d.head<2>().norm();
    m.end_x = d.x();
    if (i + 1 == std::lround(1.0 / step)) {
      m.shift_at_1s_mm = m.end_shift_mm;
      m.yaw_at_1s_deg = std::abs(dyaw) * 180 / kPi;
    }
  }
  EXPECT_FALSE(w.Unstable());
  return m;
}

void Report(const std::string& what, const Motion& m) {
  std::printf(
      "creep: %s: max shift %.4f mm (%.4f after 1 s, %.4f at the end), max yaw %.4f deg (%.4f "
      "after 1 s)\n",
      what.c_str(), m.max_shift_mm, m.shift_at_1s_mm, m.end_shift_mm, m.max_yaw_deg,
      m.yaw_at_1s_deg);
  // One property pair per load, keyed by its description (XML attribute names: no spaces).
  std::string key;
  for (char c : what) key += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  testing::Test::RecordProperty(key + "_max_shift_mm", std::to_string(m.max_shift_mm));
  testing::Test::RecordProperty(key + "_max_yaw_deg", std::to_string(m.max_yaw_deg));
}

std::string StepName(double step) { return std::to_string(std::lround(step * 1000)) + "ms"; }

// --- the lone box, per step ------------------------------------------------------------------

class WorldContactCreepBox : public testing::TestWithParam<double> {
 protected:
  void SetUp() override { Fresh(); }
  // A new world per load, so one load's end state is not the next one's start.
  void Fresh() {
    setup_ = WithStep(GetParam());
    w_ = MakeRig(setup_, kData + "sole_box.urdf");
    ASSERT_TRUE(w_);
    ASSERT_EQ(w_->num_servos(), 0);
    mu_ = setup_.simulation().floor().mu();
    weight_ = kBoxMass * setup_.simulation().gravity();
  }
  std::string Name(const std::string& what) const { return what + " @" + StepName(GetParam()); }
  simloid::Setup setup_;
  std::unique_ptr<World> w_;
  double mu_ = 0, weight_ = 0;
};

// 0.6 of the sliding limit mu m g, back and forth along x at the gait frequencies: the push a
// stance sole feels from a swinging leg. Any net drift is creep.
TEST_P(WorldContactCreepBox, OscillatingSubLimitPushHolds) {
  for (double hz : {2.0, 5.0, 10.0}) {
    Fresh();
    ASSERT_TRUE(w_);
    const double amplitude = 0.6 * mu_ * weight_;
    const Motion m = Push(*w_, GetParam(), kHoldSeconds, [&](double t) {
      return std::pair{Eigen::Vector3d(amplitude * std::sin(2 * kPi * hz * t), 0, 0),
                       Eigen::Vector3d::Zero()};
    });
    Report(Name("box, 0.6 mu m g at " + std::to_string(static_cast<int>(hz)) + " Hz"), m);
    EXPECT_LT(m.max_shift_mm, 1.0) << hz << " Hz";
    EXPECT_LT(m.max_yaw_deg, 1.0) << hz << " Hz";
  }
}

// Static yaw limit of a box on its 4 corner contacts, each carrying m g / 4 at (±a, ±b) from
// the centre. Isotropic friction opposes each corner's tangential motion with mu m g / 4 at the
// corner distance r = sqrt(a^2 + b^2): T = mu m g r (0.172 N·m here), the estimate the issue
// asks for. The setup's pyramid friction bounds the two world axes separately, |fx|, |fy| <=
// mu N, so a corner resists a torque a fy - b fx up to mu N (a + b): T_pyramid = mu m g (a + b)
// (0.235 N·m, 1.37x). Both are held at 0.9, steady (the spin gait's twist): the second is the
// limit the contact really has, the stricter test of its grip.
TEST_P(WorldContactCreepBox, YawTorqueBelowTheStaticLimitHolds) {
  const double isotropic = mu_ * weight_ * std::hypot(kBoxHalfX, kBoxHalfY);
  const double pyramid = mu_ * weight_ * (kBoxHalfX + kBoxHalfY);
  for (const auto& [name, limit] :
       {std::pair{"mu m g r", isotropic}, std::pair{"mu m g (a + b)", pyramid}}) {
    Fresh();
    ASSERT_TRUE(w_);
    const Motion m = Push(*w_, GetParam(), kHoldSeconds, [&](double) {
      return std::pair{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.9 * limit)};
    });
    Report(Name("box, yaw torque 0.9 " + std::string(name) + " = " + std::to_string(0.9 * limit) +
                " N m"),
           m);
    EXPECT_LT(m.max_yaw_deg, 1.0) << name;
    EXPECT_LT(m.max_shift_mm, 1.0) << name;
  }
}

// The other side of the pyramid limit: 1.1 T_pyramid must turn the box, or the hold above says
// nothing about the limit.
TEST_P(WorldContactCreepBox, YawTorqueAboveTheLimitTurns) {
  const double pyramid = mu_ * weight_ * (kBoxHalfX + kBoxHalfY);
  const Motion m = Push(*w_, GetParam(), 1.0, [&](double) {
    return std::pair{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.1 * pyramid)};
  });
  Report(Name("box, yaw torque 1.1 mu m g (a + b), 1 s"), m);
  EXPECT_GT(m.max_yaw_deg, 10.0);
}

// Normal load 0.5..1.5 m g (a vertical force of ±0.5 m g) under a steady 0.4 mu m g push: at
// the lightest moment the limit is still 0.5 mu m g, above the push. A contact that lost its
// grip for a step while unloading would ratchet forward here.
TEST_P(WorldContactCreepBox, VaryingNormalLoadUnderSubLimitPushHolds) {
  for (double hz : {2.0, 5.0, 10.0}) {
    Fresh();
    ASSERT_TRUE(w_);
    const Motion m = Push(*w_, GetParam(), kHoldSeconds, [&](double t) {
      return std::pair{
          Eigen::Vector3d(0.4 * mu_ * weight_, 0, 0.5 * weight_ * std::sin(2 * kPi * hz * t)),
          Eigen::Vector3d::Zero()};
    });
    Report(Name("box, load 1 +- 0.5 m g at " + std::to_string(static_cast<int>(hz)) +
                " Hz, push 0.4 mu m g"),
           m);
    EXPECT_LT(m.max_shift_mm, 1.0) << hz << " Hz";
    EXPECT_LT(m.max_yaw_deg, 1.0) << hz << " Hz";
  }
}

// Near the limit, both sides. The load dips to 0.45 m g (±0.55 m g) under the same 0.4 mu m g
// push: the grip's margin at the dip is only 1.125x, and a measurement made before these tests
// (outside the repository) reported a 1.2 mm creep there, so it gets its own hold. At ±0.7 m g
// the load dips to 0.3 m g, below push / mu: the box must then slip, or the hold proves nothing.
TEST_P(WorldContactCreepBox, NearLimitLoadDipHoldsAndDeeperDipSlips) {
  for (double hz : {2.0, 5.0, 10.0}) {
    for (double swing : {0.55, 0.7}) {
      Fresh();
      ASSERT_TRUE(w_);
      const Motion m = Push(*w_, GetParam(), kHoldSeconds, [&](double t) {
        return std::pair{
            Eigen::Vector3d(0.4 * mu_ * weight_, 0, swing * weight_ * std::sin(2 * kPi * hz * t)),
            Eigen::Vector3d::Zero()};
      });
      Report(Name("box, load 1 +- " + std::to_string(swing).substr(0, 4) + " m g at " +
                  std::to_string(static_cast<int>(hz)) + " Hz, push 0.4 mu m g"),
             m);
      if (swing < 0.6) {
        EXPECT_LT(m.max_shift_mm, 1.0) << hz << " Hz";
      } else {
        EXPECT_GT(m.max_shift_mm, 10.0) << hz << " Hz";
      }
    }
  }
}

// Above the limit the box must slide, and at Coulomb's rate: a = F / m - mu g. A contact that
// held past its limit (or slid freely) fails here; the 30 % margin absorbs the soft contact's
// start-up and the pyramid's axis alignment, not a wrong law.
TEST_P(WorldContactCreepBox, PushAboveTheLimitSlidesAtCoulombsRate) {
  const double seconds = 1.0;
  const double force = 1.5 * mu_ * weight_;
  const Motion m = Push(*w_, GetParam(), seconds, [&](double) {
    return std::pair{Eigen::Vector3d(force, 0, 0), Eigen::Vector3d::Zero()};
  });
  const double expected = force / kBoxMass - mu_ * setup_.simulation().gravity();
  const double measured = 2 * m.end_x / (seconds * seconds);
  std::printf("creep: %s: slid %.1f mm in %.1f s, a = %.3f m/s^2 (Coulomb %.3f)\n",
              Name("box, 1.5 mu m g").c_str(), 1e3 * m.end_x, seconds, measured, expected);
  RecordProperty("acceleration", std::to_string(measured));
  EXPECT_NEAR(measured, expected, 0.3 * expected);
  EXPECT_LT(m.max_yaw_deg, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Steps, WorldContactCreepBox, testing::Values(0.01, 0.02),
                         [](const testing::TestParamInfo<double>& param) {
                           return StepName(param.param);
                         });

// --- a Bioloid foot carrying half the robot ------------------------------------------------

// The real sole (10.1 x 6.1 cm box under the ankle box), with the ankle's share of the robot
// pressing on it as a vertical force at the foot's centre of mass: the light foot body against
// a heavy load is the case the box does not cover.
class WorldContactCreepFoot : public testing::TestWithParam<double> {};

TEST_P(WorldContactCreepFoot, LoadedFootUnderOscillatingSubLimitPushHolds) {
  const simloid::Setup setup = WithStep(GetParam());
  auto robot = LoadRobotModel(kBioloid);
  ASSERT_TRUE(robot.ok());
  const double g = setup.simulation().gravity();
  const double mu = setup.simulation().floor().mu();
  const double normal = 0.5 * (*robot)->total_mass() * g;  // the foot's weight included
  for (double hz : {2.0, 5.0, 10.0}) {
    auto w = MakeRig(setup, kData + "lone_foot.urdf");
    ASSERT_TRUE(w);
    const double foot_weight = w->model().total_mass() * g;
    const Motion m = Push(*w, GetParam(), kHoldSeconds, [&](double t) {
      return std::pair{Eigen::Vector3d(0.6 * mu * normal * std::sin(2 * kPi * hz * t), 0,
                                       -(normal - foot_weight)),
                       Eigen::Vector3d::Zero()};
    });
    Report("foot, " + std::to_string(normal) + " N load, 0.6 mu N at " +
               std::to_string(static_cast<int>(hz)) + " Hz @" + StepName(GetParam()),
           m);
    EXPECT_LT(m.max_shift_mm, 1.0) << hz << " Hz";
    EXPECT_LT(m.max_yaw_deg, 1.0) << hz << " Hz";
    std::printf("creep: foot sole lowest point %.3f mm\n", 1e3 * w->left_sole().lowest_z);
    EXPECT_GT(w->left_sole().lowest_z, -0.001);
  }
}

// The foot's yaw hold: 0.9 mu N r, r the sole's corner distance (10.1 x 6.1 cm). Its load sits
// 1 cm behind the sole's centre, so the corners carry unequal shares; about the sole's centre
// the isotropic limit is still sum(mu N_i r) = mu N r, whatever the shares. Another pivot may
// need less, but the pyramid's (a + b) / r = 1.37 leaves room for it.
TEST_P(WorldContactCreepFoot, LoadedFootUnderYawTorqueHolds) {
  const simloid::Setup setup = WithStep(GetParam());
  auto robot = LoadRobotModel(kBioloid);
  ASSERT_TRUE(robot.ok());
  const double g = setup.simulation().gravity();
  const double mu = setup.simulation().floor().mu();
  const double normal = 0.5 * (*robot)->total_mass() * g;
  auto w = MakeRig(setup, kData + "lone_foot.urdf");
  ASSERT_TRUE(w);
  const double foot_weight = w->model().total_mass() * g;
  const double torque = 0.9 * mu * normal * std::hypot(0.0505, 0.0305);
  const Motion m = Push(*w, GetParam(), kHoldSeconds, [&](double) {
    return std::pair{Eigen::Vector3d(0, 0, -(normal - foot_weight)), Eigen::Vector3d(0, 0, torque)};
  });
  Report("foot, " + std::to_string(normal) + " N load, yaw 0.9 mu N r = " + std::to_string(torque) +
             " N m @" + StepName(GetParam()),
         m);
  EXPECT_LT(m.max_yaw_deg, 1.0);
  EXPECT_LT(m.max_shift_mm, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Steps, WorldContactCreepFoot, testing::Values(0.01, 0.02),
                         [](const testing::TestParamInfo<double>& param) {
                           return StepName(param.param);
                         });

// --- the standing robot's soles ----------------------------------------------------------------

// deploy/setups/stand.pbtxt (AX-12 servos, 0.01 s steps; and the same at 0.02 s) holding the
// zero pose: a loaded sole that sinks a millimetre stands on penetration, not on the floor. The
// robot starts with its soles on the plane and drops into the soft contact in the first steps;
// that transient's depth is printed, the settled depth at 1 s and 5 s is the test.
class WorldContactCreepStand : public testing::TestWithParam<double> {};

TEST_P(WorldContactCreepStand, LoadedSolesPenetrateLessThanAMillimetre) {
  auto setup = LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/stand.pbtxt", {}});
  ASSERT_TRUE(setup.ok()) << (setup.ok() ? "" : setup.error().message);
  ASSERT_EQ(setup->servo().model(), ServoModel::AX12);
  setup->mutable_simulation()->set_step_seconds(GetParam());
  auto w = MakeRig(*setup, kBioloid);
  ASSERT_TRUE(w);
  std::vector<double> zeros(w->num_servos(), 0.0);
  w->SetTargets(zeros);
  double deepest = 0;
  for (double check : {1.0, 5.0}) {
    while (w->time() < check - 1e-9) {
      w->Step();
      deepest = std::min({deepest, w->left_sole().lowest_z, w->right_sole().lowest_z});
    }
    const double low = std::min(w->left_sole().lowest_z, w->right_sole().lowest_z);
    std::printf(
        "creep: standing @%s, lowest sole point at %.0f s: %.3f mm (deepest so far %.3f mm)\n",
        StepName(GetParam()).c_str(), check, 1e3 * low, 1e3 * deepest);
    RecordProperty("lowest_mm_at_" + std::to_string(static_cast<int>(check)) + "s",
                   std::to_string(1e3 * low));
    EXPECT_GT(low, -0.001) << "at " << check << " s";
  }
  RecordProperty("deepest_mm", std::to_string(1e3 * deepest));
  EXPECT_FALSE(w->Unstable());
}

INSTANTIATE_TEST_SUITE_P(Steps, WorldContactCreepStand, testing::Values(0.01, 0.02),
                         [](const testing::TestParamInfo<double>& param) {
                           return StepName(param.param);
                         });

}  // namespace
}  // namespace simloid::sim
