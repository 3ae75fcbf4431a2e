// The ODE world with the default setup: standing, the AX-12 servo model, sensors,
// determinism and floors (issue 2, sections 2 and 3 and "Done means").
#include "worker/sim/world.h"

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/setup_loader.h"
#include "worker/robot/ax12.h"

namespace simloid::sim {
namespace {

const std::string kBioloid = std::string(SIMLOID_SOURCE_DIR) + "/worker/models/bioloid.urdf";
const std::string kData = std::string(SIMLOID_SOURCE_DIR) + "/tests/sim/data/";
constexpr double kDeg = std::numbers::pi / 180;

std::shared_ptr<const RobotModel> Load(const std::string& path) {
  auto m = LoadRobotModel(path);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
  return m.ok() ? *m : nullptr;
}

std::unique_ptr<World> Make(const Setup& setup, const std::string& path, uint64_t seed = 1) {
  auto model = Load(path);
  if (!model) return nullptr;
  auto w = World::Create(setup, model, seed);
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message);
  return w.ok() ? std::move(*w) : nullptr;
}

Setup With(std::initializer_list<const char*> overrides) {
  Setup s = DefaultSetup();
  for (const char* o : overrides) {
    auto st = ApplyOverride(s, o);
    EXPECT_TRUE(st.ok()) << o;
  }
  return s;
}

// The zero pose commanded for 300 steps: no blow-up, the hip stays within 2 cm of its start.
void ExpectHoldsTheZeroPose(World* w) {
  ASSERT_TRUE(w);
  std::vector<double> zeros(w->num_servos(), 0.0);
  w->SetTargets(zeros);
  const Eigen::Vector3d start = w->hip_position();
  for (int i = 0; i < 300; ++i) w->Step();
  EXPECT_FALSE(w->Unstable());
  EXPECT_LT((w->hip_position() - start).norm(), 0.02);
}

TEST(BioloidWorld, BuildsTwentyWeldedBodiesOnTheFloor) {
  auto w = Make(DefaultSetup(), kBioloid);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->num_bodies(), 20);
  EXPECT_EQ(w->num_geoms(), 57);
  EXPECT_EQ(w->num_servos(), 19);
  EXPECT_EQ(w->num_accelerometer_boards(), 8);
  EXPECT_EQ(w->accelerometers().size(), 16u);
  EXPECT_NEAR(w->shoulder_height(), 0.34, 0.01);
  EXPECT_NEAR(w->feet_midpoint().z(), 0.0045, 1e-9);  // sole centres, 9 mm soles on z = 0
  EXPECT_NEAR(w->feet_midpoint().y(), 0.0, 1e-12);
  EXPECT_EQ(w->servo_names()[18], "waist");
  EXPECT_EQ(w->servo_index("r_knee"), 12);
  // The waist servo's axis is vertical, the knees' lateral.
  EXPECT_NEAR(std::abs(w->servos()[18].axis.z()), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(w->servos()[12].axis.y()), 1.0, 1e-12);

  auto unwelded = Make(With({"robot.weld_fixed_links=false"}), kBioloid);
  ASSERT_TRUE(unwelded);
  EXPECT_EQ(unwelded->num_bodies(), 28);
  EXPECT_NEAR((unwelded->center_of_mass() - w->center_of_mass()).norm(), 0, 1e-12);
  // Welding keeps every link where it was, board frames included.
  for (size_t l = 0; l < w->model().links().size(); ++l) {
    EXPECT_LT((w->link_pose(l).translation() - unwelded->link_pose(l).translation()).norm(), 1e-12);
  }
}

TEST(BioloidWorld, LeftAndRightBodiesStartMirrored) {
  auto w = Make(DefaultSetup(), kBioloid);
  ASSERT_TRUE(w);
  const auto& links = w->model().links();
  for (size_t l = 0; l < links.size(); ++l) {
    if (links[l].name.rfind("l_", 0) != 0) continue;
    const int r = w->model().FindLink("r_" + links[l].name.substr(2));
    Eigen::Vector3d pl = w->link_pose(l).translation(), pr = w->link_pose(r).translation();
    EXPECT_LT((pl - Eigen::Vector3d(pr.x(), -pr.y(), pr.z())).norm(), 1e-9) << links[l].name;
  }
}

// "the zero pose held for 25 s at 0.01 s steps without falling (hip within 2 cm)".
// Both servo models; the AX-12's compliance (slope 32: full torque 9.4° from the goal) lets the
// gravity-loaded joints sag up to about 2.5°, the ideal servo holds them within 1°.
class HoldsTheZeroPose : public testing::TestWithParam<const char*> {};

TEST_P(HoldsTheZeroPose, For25Seconds) {
  const simloid::Setup setup = With({GetParam()});
  const bool ax12 = setup.servo().model() == simloid::ServoModel::AX12;
  ASSERT_DOUBLE_EQ(setup.simulation().step_seconds(), 0.01);
  auto w = Make(setup, kBioloid);
  ASSERT_TRUE(w);
  std::vector<double> zeros(w->num_servos(), 0.0);
  w->SetTargets(zeros);
  const Eigen::Vector3d start = w->hip_position();
  double worst = 0;
  for (int i = 0; i < 2500; ++i) {
    w->Step();
    worst = std::max(worst, (w->hip_position() - start).norm());
    ASSERT_FALSE(w->Unstable()) << "step " << i;
  }
  EXPECT_LT(worst, 0.02);
  EXPECT_NEAR(w->time(), 25.0, 1e-9);
  EXPECT_EQ(w->steps(), 2500u);
  EXPECT_TRUE(w->left_foot_contact());
  EXPECT_TRUE(w->right_foot_contact());
  EXPECT_GT(w->shoulder_height(), 0.33);
  // Upright and still: flat boards feel gravity only along their normal.
  for (double a : w->accelerometers()) EXPECT_LT(std::abs(a), 0.1);
  for (int i = 0; i < w->num_servos(); ++i) {
    EXPECT_LT(std::abs(w->angle_rad(i)), (ax12 ? 3 : 1) * kDeg) << w->servo_names()[i];
    EXPECT_LT(std::abs(w->present_load(i)), 0.5) << w->servo_names()[i];
  }
}
INSTANTIATE_TEST_SUITE_P(BioloidWorld, HoldsTheZeroPose,
                         testing::Values("servo.model=AX12", "servo.model=IDEAL"));

TEST(BioloidWorld, UnweldedModelStandsToo) {
  auto w = Make(With({"robot.weld_fixed_links=false"}), kBioloid);
  ExpectHoldsTheZeroPose(w.get());
}

// --- the AX-12 servo model on a rig --------------------------------------------------------

struct Trace {
  std::vector<double> t, angle;
};

Trace Drive(World& w, int servo, double target, int steps) {
  std::vector<double> targets(w.num_servos(), 0.0);
  targets[servo] = target;
  w.SetTargets(targets);
  Trace tr;
  for (int i = 0; i < steps; ++i) {
    w.Step();
    tr.t.push_back(w.time());
    tr.angle.push_back(w.angle_rad(servo));
  }
  return tr;
}

TEST(IdealServo, NinetyDegreeStepIsSpeedLimitedWithoutOvershoot) {
  const simloid::Setup setup = With({"servo.model=IDEAL"});
  auto w = Make(setup, kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int turn = w->servo_index("turn");
  const double speed = setup.servo().no_load_speed_rad_s();
  const double goal = std::numbers::pi / 2;
  const Trace tr = Drive(*w, turn, goal, 200);
  double reached = -1, peak = 0;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    // Never faster than the no-load speed (one step of slack for the discrete motor).
    EXPECT_LE(tr.angle[i], speed * tr.t[i] + 1e-6) << "t=" << tr.t[i];
    peak = std::max(peak, tr.angle[i]);
    if (reached < 0 && tr.angle[i] >= goal - 1 * kDeg) reached = tr.t[i];
  }
  ASSERT_GT(reached, 0) << "never reached 89 degrees";
  EXPECT_GE(reached, (goal - 1 * kDeg) / speed);
  EXPECT_LT(reached, 1.0);
  EXPECT_LT(peak - goal, 2 * kDeg);
  EXPECT_NEAR(tr.angle.back(), goal, 0.5 * kDeg);
  // The readouts: quantized position, speed at rest, load small without gravity.
  EXPECT_EQ(w->present_position_units(turn), RadToAx12Units(w->angle_rad(turn)));
  EXPECT_NEAR(w->present_position_rad(turn), w->angle_rad(turn), kAx12RadPerUnit);
  EXPECT_NEAR(w->present_speed_rad_s(turn), 0, 0.05);
}

TEST(IdealServo, LiftsAgainstGravityAndReportsLoad) {
  auto w = Make(With({"servo.model=IDEAL"}), kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int lift = w->servo_index("lift");
  // Positive lift angles lower the arm (+x towards -z about +y); hold it at -0.3 rad, raised.
  const Trace tr = Drive(*w, lift, -0.3, 150);
  EXPECT_NEAR(tr.angle.back(), -0.3, 1 * kDeg);
  // Holding a 50 g arm with its CoM 5 cm out takes about 0.0245 * cos(0.3) N·m, upwards.
  const double expected = -0.05 * 9.81 * 0.05 * std::cos(0.3) / w->motor_torque_limit(lift);
  EXPECT_NEAR(w->present_load(lift), expected, 0.2 * std::abs(expected));
}

TEST(IdealServo, CommandsPastAStopStayWithinIt) {
  auto w = Make(With({"servo.model=IDEAL"}), kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int lift = w->servo_index("lift"), turn = w->servo_index("turn");
  std::vector<double> targets(w->num_servos(), 0.0);
  targets[lift] = 1.2;   // stop at 0.5
  targets[turn] = -3.0;  // stop at -2.5
  w->SetTargets(targets);
  EXPECT_DOUBLE_EQ(w->target_rad(lift), 0.5);
  EXPECT_DOUBLE_EQ(w->target_rad(turn), -2.5);
  for (int i = 0; i < 200; ++i) {
    w->Step();
    EXPECT_LE(w->angle_rad(lift), 0.5 + 0.01);
    EXPECT_GE(w->angle_rad(turn), -2.5 - 0.01);
  }
  // A limp servo: gravity drops the arm onto its stop, which holds it. ODE notices the stop
  // one step after the arm passes it, so the impact may sink in by about speed * step.
  w->SetTorqueRegisters(lift, 1023, 0);
  targets[lift] = 0;
  w->SetTargets(targets);
  for (int i = 0; i < 200; ++i) {
    w->Step();
    EXPECT_LE(w->angle_rad(lift), 0.5 + 2 * kDeg);
  }
  EXPECT_NEAR(w->angle_rad(lift), 0.5, 0.01);
  EXPECT_EQ(w->present_load(lift), 0.0);
}

TEST(IdealServo, TargetUnitsAndTorqueRegisters) {
  auto w = Make(With({"servo.model=IDEAL"}), kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int turn = w->servo_index("turn");
  w->SetTargetUnits(turn, 512 + 100);
  EXPECT_NEAR(w->target_rad(turn), 100 * 300.0 / 1024 * kDeg, 1e-12);
  EXPECT_EQ(w->present_position_units(turn), 512);
  w->SetTorqueRegisters(turn, 1023, 512);
  EXPECT_NEAR(w->motor_torque_limit(turn), 1.62 * 512 / 1023, 1e-12);
  w->SetTorqueRegisters(turn, 0, 1023);
  EXPECT_EQ(w->motor_torque_limit(turn), 0.0);
}

TEST(IdealServo, BacklashDeadBandLeavesAnError) {
  auto w = Make(With({"servo.model=IDEAL", "servo.backlash_rad=0.1"}), kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int turn = w->servo_index("turn");
  const Trace tr = Drive(*w, turn, 0.5, 200);
  // The motor stops once the error is inside half the play.
  EXPECT_NEAR(tr.angle.back(), 0.45, 0.5 * kDeg);
}

// --- the AX12 servo model on the rig (docs/servo.md) ----------------------------------------

// Speed of `servo` at every step while driving towards a far target.
std::vector<double> SpeedsTowards(World& w, int servo, double target, int steps) {
  std::vector<double> targets(w.num_servos(), 0.0);
  targets[servo] = target;
  w.SetTargets(targets);
  std::vector<double> speed;
  for (int i = 0; i < steps; ++i) {
    w.Step();
    speed.push_back(w.present_speed_rad_s(servo));
  }
  return speed;
}

// The turn arm's own inertia about its axis: 4.3e-5 + 0.05 kg * (5 cm)^2 (servo_rig.urdf).
constexpr double kTurnArmInertia = 4.3e-5 + 0.05 * 0.05 * 0.05;

TEST(Ax12Servo, TorqueFallsLinearlyWithSpeedAndNeverExceedsNoLoadSpeed) {
  // No friction, and a large rotor so the run-up spans many steps: the joint then carries
  // J = arm + rotor * ratio^2 and the only torque on it is the motor's.
  const simloid::Setup setup =
      With({"servo.model=AX12", "servo.friction_nm_per_rad_s=0",
            "servo.ax12.rotor_inertia_kgm2=1e-6", "servo.ax12.backlash_rad=0"});
  auto w = Make(setup, kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int turn = w->servo_index("turn");
  const double stall = 16.5 * 0.0980665, no_load = (std::numbers::pi / 3) / 0.196;  // 10 V
  const double inertia = kTurnArmInertia + 1e-6 * 254 * 254;
  const double h = setup.simulation().step_seconds();
  const std::vector<double> v =
      SpeedsTowards(*w, turn, 2.4, 60);  // 1.6 rad in 0.6 s: before the stop
  double prev = 0;
  bool checked = false;
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_LE(v[i], no_load) << "step " << i;
    // The torque the motion shows: J * dv/dt over the step ending at v[i].
    const double torque = inertia * (v[i] - prev) / h;
    if (!checked && v[i] >= no_load / 2) {
      // Torque at half the no-load speed is half the stall torque (within 5 %; the crossing
      // step's speed is a little past one half, the line predicts its torque).
      EXPECT_NEAR(torque, stall * (1 - v[i] / no_load), 0.05 * stall / 2);
      EXPECT_NEAR(torque, stall / 2, 0.05 * stall / 2 + stall * (v[i] - no_load / 2) / no_load);
      EXPECT_TRUE(w->torque_saturated(turn));
      checked = true;
    }
    prev = v[i];
  }
  EXPECT_TRUE(checked) << "never reached half the no-load speed";
}

TEST(Ax12Servo, LoadedJointDeflectsByTheComplianceSlope) {
  // The lift arm held horizontal: 50 g at 5 cm load it with 0.0245 N·m. A low torque limit
  // (register 200) makes the slope soft enough to measure: full torque 32 units past the
  // one-unit margin, starting from the punch.
  const simloid::Setup setup =
      With({"servo.model=AX12", "servo.torque_register=200", "servo.ax12.backlash_rad=0"});
  auto w = Make(setup, kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int lift = w->servo_index("lift");
  std::vector<double> targets(w->num_servos(), 0.0);
  w->SetTargets(targets);
  for (int i = 0; i < 300; ++i) w->Step();
  const double limit = 16.5 * 0.0980665 * 200 / 1023;
  EXPECT_NEAR(w->motor_torque_limit(lift), limit, 1e-12);
  const double punch = limit * 32 / 1023;
  const double k = (limit - punch) / (32 * kAx12RadPerUnit);
  const double angle = w->angle_rad(lift);
  const double load = 0.05 * 9.81 * 0.05 * std::cos(angle);
  // Gravity pulls the arm's +x end down: positive angles (lift_arm rotates about +y).
  const double expected = kAx12RadPerUnit + (load - punch) / k;
  EXPECT_GT(angle, 0);
  EXPECT_NEAR(angle, expected, 0.1 * expected);
  EXPECT_NEAR(w->present_speed_rad_s(lift), 0, 1e-3);

  // Backlash adds half its width to the deflection: the gears engage only past the play.
  auto loose =
      Make(With({"servo.model=AX12", "servo.torque_register=200", "servo.ax12.backlash_rad=0.04"}),
           kData + "servo_rig.urdf");
  ASSERT_TRUE(loose);
  loose->SetTargets(targets);
  for (int i = 0; i < 300; ++i) loose->Step();
  EXPECT_NEAR(loose->angle_rad(lift) - angle, 0.02, 0.1 * 0.02);
}

TEST(Ax12Servo, BacklashIsADeadBandAroundTheTarget) {
  // The unloaded turn arm stops inside the dead band (margin + half the backlash) and stays.
  auto w =
      Make(With({"servo.model=AX12", "servo.ax12.backlash_rad=0.1"}), kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int turn = w->servo_index("turn");
  const Trace tr = Drive(*w, turn, 0.5, 300);
  const double band = 0.05 + kAx12RadPerUnit;
  EXPECT_LT(tr.angle.back(), 0.5 - band + 0.01);
  EXPECT_GT(tr.angle.back(), 0.5 - band - 0.03);
  EXPECT_NEAR(w->present_speed_rad_s(turn), 0, 1e-3);
  EXPECT_NEAR(w->motor_torque(turn), 0.0, 1e-6);  // only the motor's braking of a resting arm
}

TEST(Ax12Servo, SupplyVoltageSetsStallTorque) {
  auto at12 =
      Make(With({"servo.model=AX12", "servo.ax12.supply_voltage_v=12"}), kData + "servo_rig.urdf");
  auto at7 =
      Make(With({"servo.model=AX12", "servo.ax12.supply_voltage_v=7"}), kData + "servo_rig.urdf");
  ASSERT_TRUE(at12 && at7);
  EXPECT_NEAR(at12->motor_torque_limit(0), 1.5, 1e-12);              // e-Manual, 12 V
  EXPECT_NEAR(at7->motor_torque_limit(0), 12.0 * 0.0980665, 1e-12);  // manual, 7 V
}

TEST(Ax12Servo, LimpServoFallsOnItsStop) {
  auto w = Make(With({"servo.model=AX12"}), kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  const int lift = w->servo_index("lift");
  w->SetTorqueRegisters(lift, 1023, 0);
  std::vector<double> targets(w->num_servos(), 0.0);
  w->SetTargets(targets);
  for (int i = 0; i < 200; ++i) {
    w->Step();
    EXPECT_LE(w->angle_rad(lift), 0.5 + 2 * kDeg);
  }
  EXPECT_NEAR(w->angle_rad(lift), 0.5, 0.01);
  EXPECT_EQ(w->present_load(lift), 0.0);
}

TEST(Accelerometers, BoardFeelsGravityAlongItsAxis) {
  auto w = Make(DefaultSetup(), kData + "servo_rig.urdf");
  ASSERT_TRUE(w);
  ASSERT_EQ(w->num_accelerometer_boards(), 1);
  for (int i = 0; i < 50; ++i) w->Step();
  // The rig's board points its x axis up: at rest it reads +g.
  EXPECT_NEAR(w->accelerometers()[0], 9.81 / 11.72, 1e-3);
  EXPECT_NEAR(w->accelerometers()[1], 0.0, 1e-3);
}

// A ROS-style description (tests/robot/data): the IMU is a massless frame merged into the
// torso, turned so that its x axis points up; the merged board must still read +g on x.
TEST(Accelerometers, MergedMasslessBoardKeepsItsAxes) {
  auto w = Make(DefaultSetup(),
                std::string(SIMLOID_SOURCE_DIR) + "/tests/robot/data/ros_style_robot.urdf");
  ASSERT_TRUE(w);
  EXPECT_EQ(w->num_bodies(), 3);
  ASSERT_EQ(w->num_accelerometer_boards(), 1);
  std::vector<double> zeros(w->num_servos(), 0.0);
  w->SetTargets(zeros);
  for (int i = 0; i < 200; ++i) {
    w->Step();
    ASSERT_FALSE(w->Unstable());
  }
  EXPECT_NEAR(w->accelerometers()[0], 9.81 / 11.72, 1e-2);
  EXPECT_NEAR(w->accelerometers()[1], 0.0, 1e-2);
}

// --- determinism ---------------------------------------------------------------------------

std::vector<double> Run500(const Setup& setup, uint64_t seed) {
  auto w = Make(setup, kBioloid, seed);
  if (!w) return {};
  std::vector<double> targets(w->num_servos(), 0.0);
  for (int i = 0; i < 500; ++i) {
    const double s = std::sin(i * 0.05);
    targets[w->servo_index("l_hip_roll")] = 0.1 * s;
    targets[w->servo_index("r_knee")] = 0.3 * (1 + s);
    targets[w->servo_index("l_shoulder_roll")] = 0.8 * s;
    w->SetTargets(targets);
    w->Step();
  }
  auto state = w->StateVector();
  for (double a : w->accelerometers()) state.push_back(a);
  for (int i = 0; i < w->num_servos(); ++i) state.push_back(w->present_load(i));
  return state;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && !a.empty() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(Determinism, SameSetupAndSeedGiveIdenticalBits) {
  const simloid::Setup setup = DefaultSetup();
  const auto a = Run500(setup, 42);
  const auto b = Run500(setup, 42);
  EXPECT_TRUE(SameBits(a, b));
}

TEST(Determinism, QuickStepIsReseededPerWorld) {
  // QuickStep draws from ODE's global generator; the same seed must replay the same bits even
  // after another world has drawn from it in between.
  const simloid::Setup setup =
      With({"simulation.solver=QUICKSTEP", "simulation.solver_iterations=20"});
  const auto a = Run500(setup, 7);
  Run500(setup, 8);
  const auto b = Run500(setup, 7);
  EXPECT_TRUE(SameBits(a, b));
}

// --- floors --------------------------------------------------------------------------------

TEST(Floor, RoughFloorIsSeeded) {
  const simloid::Setup s1 = With({"simulation.floor.type=ROUGH", "simulation.floor.rough_seed=5"});
  const simloid::Setup s2 = With({"simulation.floor.type=ROUGH", "simulation.floor.rough_seed=6"});
  auto a = Make(s1, kBioloid), b = Make(s1, kBioloid), c = Make(s2, kBioloid);
  ASSERT_TRUE(a && b && c);
  ASSERT_EQ(a->floor_boxes().size(), s1.simulation().floor().rough_obstacles());
  ASSERT_EQ(a->floor_boxes().size(), c->floor_boxes().size());
  bool all_same = true, any_diff = false;
  for (size_t i = 0; i < a->floor_boxes().size(); ++i) {
    const auto &x = a->floor_boxes()[i], &y = b->floor_boxes()[i], &z = c->floor_boxes()[i];
    all_same = all_same && x.center == y.center && x.size == y.size && x.yaw == y.yaw;
    any_diff = any_diff || x.center != z.center;
    EXPECT_LE(x.size.z(), s1.simulation().floor().rough_max_height_m() + 1e-15);
    EXPECT_LE(x.size.head<2>().maxCoeff(), s1.simulation().floor().rough_max_size_m() + 1e-15);
    EXPECT_LE(x.center.head<2>().cwiseAbs().maxCoeff(),
              s1.simulation().floor().rough_extent_m() + 1e-15);
  }
  EXPECT_TRUE(all_same);
  EXPECT_TRUE(any_diff);
  EXPECT_TRUE(Make(DefaultSetup(), kBioloid)->floor_boxes().empty());
  // The robot starts on the clear plane and stands there.
  std::vector<double> zeros(a->num_servos(), 0.0);
  a->SetTargets(zeros);
  const Eigen::Vector3d start = a->hip_position();
  for (int i = 0; i < 200; ++i) a->Step();
  EXPECT_LT((a->hip_position() - start).norm(), 0.02);
}

TEST(Floor, RoughSeedZeroFollowsTheEpisodeSeed) {
  const simloid::Setup s = With({"simulation.floor.type=ROUGH", "simulation.floor.rough_seed=0"});
  auto a = Make(s, kBioloid, 11), b = Make(s, kBioloid, 11), c = Make(s, kBioloid, 12);
  ASSERT_TRUE(a && b && c);
  ASSERT_EQ(a->floor_boxes().size(), s.simulation().floor().rough_obstacles());
  bool all_same = true, any_diff = false;
  for (size_t i = 0; i < a->floor_boxes().size(); ++i) {
    all_same = all_same && a->floor_boxes()[i].center == b->floor_boxes()[i].center;
    any_diff = any_diff || a->floor_boxes()[i].center != c->floor_boxes()[i].center;
  }
  EXPECT_TRUE(all_same);
  EXPECT_TRUE(any_diff);
  // A fixed rough_seed ignores the episode seed.
  const simloid::Setup fixed =
      With({"simulation.floor.type=ROUGH", "simulation.floor.rough_seed=5"});
  auto d = Make(fixed, kBioloid, 11), e = Make(fixed, kBioloid, 12);
  ASSERT_TRUE(d && e);
  EXPECT_EQ(d->floor_boxes()[0].center, e->floor_boxes()[0].center);
}

TEST(Floor, BoxFrictionModelStands) {
  auto w = Make(With({"simulation.floor.friction_model=BOX", "simulation.floor.mu=5"}), kBioloid);
  ExpectHoldsTheZeroPose(w.get());
}

// --- any URDF of boxes, cylinders and spheres ----------------------------------------------

// The soles the gait figures read (worker/gait): on the floor at the start, the sole centres
// are feet_midpoint()'s, the lowest point is the sole's bottom, and once loaded it sinks below
// the plane (soft contact) without the readout moving any body.
TEST(BioloidWorld, SolesLowestPointsAndHeadings) {
  auto w = Make(DefaultSetup(), kBioloid);
  ASSERT_TRUE(w);
  const World::Sole l = w->left_sole(), r = w->right_sole();
  EXPECT_NEAR(l.lowest_z, 0.0, 1e-9);
  EXPECT_NEAR(r.lowest_z, 0.0, 1e-9);
  EXPECT_NEAR(l.yaw, 0.0, 1e-9);
  EXPECT_LT((0.5 * (l.center + r.center) - w->feet_midpoint()).norm(), 1e-12);
  EXPECT_GT(l.center.y(), r.center.y());  // +y is the robot's left
  std::vector<double> zeros(w->num_servos(), 0.0);
  w->SetTargets(zeros);
  for (int i = 0; i < 100; ++i) w->Step();
  const std::vector<double> before = w->StateVector();
  const World::Sole loaded = w->left_sole();
  EXPECT_EQ(w->StateVector(), before);
  EXPECT_LT(loaded.lowest_z, 0.0);
  EXPECT_GT(loaded.lowest_z, -0.002);
  // A tilted box's lowest point is its lowest corner, below its centre's "bottom" face.
  EXPECT_LE(loaded.lowest_z, loaded.center.z() - 0.0045 + 1e-12);
}

TEST(SmallRobot, SimulatesAndRestsOnTheFloor) {
  auto w = Make(DefaultSetup(), kData + "small_robot.urdf");
  ASSERT_TRUE(w);
  EXPECT_EQ(w->num_bodies(), 3);  // head and tail welded into the body
  EXPECT_EQ(w->num_servos(), 2);
  EXPECT_TRUE(std::isnan(w->shoulder_height()));
  EXPECT_TRUE(std::isnan(w->feet_midpoint().x()));
  const double start_z = w->hip_position().z();
  // Legs forward (-0.2 rad about +y): the tripod's centre of mass moves inside its feet.
  std::vector<double> targets = {-0.2, -0.2};
  w->SetTargets(targets);
  for (int i = 0; i < 300; ++i) {
    w->Step();
    ASSERT_FALSE(w->Unstable());
  }
  EXPECT_NEAR(w->angle_rad(0), -0.2, 1 * kDeg);
  // Resting: neither sunk into the floor nor thrown.
  EXPECT_GT(w->hip_position().z(), start_z - 0.05);
  EXPECT_LT(w->hip_position().z(), start_z + 0.01);
  EXPECT_GT(w->num_contacts(), 0);
}

}  // namespace
}  // namespace simloid::sim
