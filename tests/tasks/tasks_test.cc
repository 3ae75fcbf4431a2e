// Tasks (§3.4.4.1, §4.2.3, §4.5): fitness and every abort rule, driven by constructed
// observation sequences (the episode tests cover the same rules with physics).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/setup_loader.h"
#include "worker/tasks/task_registry.h"

namespace simloid {
namespace {

constexpr double kPi = std::numbers::pi;

std::unique_ptr<Task> Make(const std::string& type) {
  simloid::Setup s = DefaultSetup();  // fall_drop_m 0.10, max_deviation_m 0.2 (§4.2.3)
  s.mutable_task()->set_type(type);
  auto t = CreateTask(s);
  EXPECT_TRUE(t.ok()) << t.error().message;
  return std::move(t).value();
}

// A robot standing at (x, y) with its hip 0.2 m up, facing `yaw`.
TaskObservation At(double time, double x, double y, double hip_z = 0.2, double yaw = 0) {
  TaskObservation o;
  o.time = time;
  o.hip = {x, y, hip_z};
  o.feet_midpoint = {x, y, 0.0};
  o.hip_yaw = yaw;
  o.forward_axis = {std::cos(yaw), std::sin(yaw), 0};
  o.right_axis = {std::sin(yaw), -std::cos(yaw), 0};
  return o;
}

TEST(StandTask, ScoresSecondsUprightAndAbortsOnAFall) {
  auto task = Make("stand");
  task->Begin(At(0, 0, 0));
  EXPECT_FALSE(task->Check(At(5, 0, 0, 0.11)));  // 9 cm lower: still upright
  EXPECT_DOUBLE_EQ(task->Fitness(At(5, 0, 0)), 5.0);
  auto reason = task->Check(At(6.5, 0, 0, 0.0999));
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "fell");
  EXPECT_DOUBLE_EQ(task->Fitness(At(6.5, 0, 0, 0.0999)), 6.5);
}

TEST(ForwardTask, ScoresDistanceAlongTheStartHeadingOfTheFeetMidpoint) {
  auto task = Make("forward");
  // Facing 30 degrees: the walking line goes that way from the start.
  const double yaw = kPi / 6;
  task->Begin(At(0, 1, 2, 0.2, yaw));
  TaskObservation o = At(3, 1 + 0.5 * std::cos(yaw), 2 + 0.5 * std::sin(yaw), 0.2, yaw);
  EXPECT_FALSE(task->Check(o));
  EXPECT_NEAR(task->Fitness(o), 0.5, 1e-12);
  // Only the feet count for the distance: a hip leaning forward does not.
  o.hip += Eigen::Vector3d(0.05 * std::cos(yaw), 0.05 * std::sin(yaw), 0);
  EXPECT_NEAR(task->Fitness(o), 0.5, 1e-12);
  // Walking backwards scores negative.
  EXPECT_NEAR(task->Fitness(At(4, 1 - 0.3 * std::cos(yaw), 2 - 0.3 * std::sin(yaw))), -0.3, 1e-12);
}

TEST(ForwardTask, AbortsOffTheLineByTheHipAndKeepsTheDistance) {
  auto task = Make("forward");
  task->Begin(At(0, 0, 0));
  EXPECT_FALSE(task->Check(At(1, 1.0, 0.19)));
  TaskObservation off = At(2, 1.2, -0.21);
  auto reason = task->Check(off);
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "off_line");
  EXPECT_NEAR(task->Fitness(off), 1.2, 1e-12);
}

// deviation_penalty_per_m: the largest distance of the hip from the line so far costs fitness,
// not the distance now (a gait that swung out and back is not forgiven), for forward and
// sideways alike.
TEST(ForwardTask, DeviationPenaltyChargesTheLargestDistanceFromTheLine) {
  simloid::Setup s = DefaultSetup();
  s.mutable_task()->set_type("forward");
  s.mutable_task()->set_deviation_penalty_per_m(2.0);
  auto task = std::move(CreateTask(s)).value();
  task->Begin(At(0, 0, 0));
  EXPECT_FALSE(task->Check(At(1, 0.5, 0.15)));
  TaskObservation back = At(2, 1.0, -0.05);
  EXPECT_FALSE(task->Check(back));
  EXPECT_NEAR(task->Fitness(back), 1.0 - 2.0 * 0.15, 1e-12);
  s.mutable_task()->set_type("sideways");
  auto sideways = std::move(CreateTask(s)).value();
  sideways->Begin(At(0, 0, 0));  // right is -y; off the line is along x
  TaskObservation o = At(3, -0.1, -0.6);
  EXPECT_FALSE(sideways->Check(o));
  EXPECT_NEAR(sideways->Fitness(o), 0.6 - 2.0 * 0.1, 1e-12);
  // Without the penalty the same walk scores its distance alone.
  auto plain = Make("forward");
  plain->Begin(At(0, 0, 0));
  EXPECT_FALSE(plain->Check(At(1, 0.5, 0.15)));
  EXPECT_EQ(plain->Fitness(back), 1.0);
}

TEST(ForwardTask, AbortsOnAFall) {
  auto task = Make("forward");
  task->Begin(At(0, 0, 0, 0.25));
  EXPECT_FALSE(task->Check(At(1, 0.3, 0, 0.16)));
  auto reason = task->Check(At(1.2, 0.35, 0, 0.149));
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "fell");
}

TEST(SidewaysTask, ScoresAlongTheRightAxis) {
  auto task = Make("sideways");
  task->Begin(At(0, 0, 0));  // facing +x, so right is -y
  TaskObservation o = At(5, 0.05, -0.8);
  EXPECT_FALSE(task->Check(o));
  EXPECT_NEAR(task->Fitness(o), 0.8, 1e-12);
  // Off the sideways line means drifting forward or back.
  auto reason = task->Check(At(6, 0.25, -1.0));
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "off_line");
}

TEST(TurnTask, AccumulatesUnwrappedYawInDegrees) {
  auto task = Make("turn");
  task->Begin(At(0, 0, 0, 0.2, 3.0));
  // Three full turns in 0.3 rad steps, through the +-pi wrap many times.
  double yaw = 3.0;
  for (int k = 1; k <= 63; ++k) {
    yaw = std::remainder(3.0 + 0.3 * k, 2 * kPi);  // wrapped like atan2
    ASSERT_FALSE(task->Check(At(k * 0.01, 0.01, 0, 0.2, yaw)));
  }
  EXPECT_NEAR(task->Fitness(At(0.63, 0.01, 0, 0.2, yaw)), 0.3 * 63 * 180 / kPi, 1e-9);
  // Turning back undoes progress: the fitness is the net turn.
  for (int k = 1; k <= 21; ++k) {
    yaw = std::remainder(yaw - 0.3, 2 * kPi);
    ASSERT_FALSE(task->Check(At(1 + k * 0.01, 0.01, 0, 0.2, yaw)));
  }
  EXPECT_NEAR(task->Fitness(At(1.21, 0.01, 0, 0.2, yaw)), 0.3 * 42 * 180 / kPi, 1e-9);
}

TEST(TurnTask, TurningEitherWayScoresPositive) {
  auto task = Make("turn");
  task->Begin(At(0, 0, 0));
  ASSERT_FALSE(task->Check(At(0.1, 0, 0, 0.2, -0.5)));
  EXPECT_NEAR(task->Fitness(At(0.1, 0, 0, 0.2, -0.5)), 0.5 * 180 / kPi, 1e-9);
}

TEST(TurnTask, AbortsOutsideTheCircleOrOnAFall) {
  auto task = Make("turn");
  task->Begin(At(0, 1, 1));
  EXPECT_FALSE(task->Check(At(1, 1.14, 1.14, 0.2, 1.0)));  // 0.198 m from the start
  TaskObservation out = At(2, 1.15, 1.15, 0.2, 1.2);       // 0.212 m
  auto reason = task->Check(out);
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "left_circle");
  EXPECT_NEAR(task->Fitness(out), 1.2 * 180 / kPi, 1e-9);

  auto falling = Make("turn");
  falling->Begin(At(0, 0, 0));
  auto fell = falling->Check(At(1, 0, 0, 0.05));
  ASSERT_TRUE(fell);
  EXPECT_EQ(*fell, "fell");
}

TEST(TaskRegistry, AbortThresholdsComeFromTheSetup) {
  simloid::Setup s = DefaultSetup();
  s.mutable_task()->set_type("forward");
  s.mutable_task()->set_max_deviation_m(0.5);
  s.mutable_task()->set_fall_drop_m(0.02);
  auto task = std::move(CreateTask(s)).value();
  task->Begin(At(0, 0, 0));
  EXPECT_FALSE(task->Check(At(1, 0, 0.4)));
  EXPECT_EQ(task->Check(At(1, 0, 0.0, 0.179)).value_or(""), "fell");
}

TEST(TaskRegistry, UnknownNamesListTheKnownOnes) {
  simloid::Setup s = DefaultSetup();
  s.mutable_task()->set_type("backflip");
  auto t = CreateTask(s);
  ASSERT_FALSE(t.ok());
  for (const char* name : {"backflip", "stand", "forward", "sideways", "turn", "sphere",
                           "rastrigin", "ellipsoid", "rosenbrock"})
    EXPECT_NE(t.error().message.find(name), std::string::npos) << t.error().message;
  s.mutable_task()->set_type("sphere");
  EXPECT_FALSE(CreateTask(s).ok());  // analytic: no episode
}

TEST(AnalyticTasks, SphereAndRastrigin) {
  simloid::Setup s = DefaultSetup();
  EXPECT_FALSE(IsAnalyticTask("forward"));
  EXPECT_FALSE(EvaluateAnalyticTask(s, std::vector<double>{1.0}).has_value());
  EXPECT_TRUE(IsAnalyticTask("sphere"));
  EXPECT_TRUE(IsAnalyticTask("rastrigin"));
  s.mutable_task()->set_type("sphere");
  EXPECT_DOUBLE_EQ(*EvaluateAnalyticTask(s, std::vector<double>{1, -2, 0.5}), -5.25);
  s.mutable_task()->set_type("rastrigin");
  EXPECT_DOUBLE_EQ(*EvaluateAnalyticTask(s, std::vector<double>{0, 0, 0}), 0.0);
  // Integer points are local optima of the cosine term: 10n + sum(g^2 - 10).
  EXPECT_NEAR(*EvaluateAnalyticTask(s, std::vector<double>{1, -2}), -(20 + (1 - 10) + (4 - 10)),
              1e-9);
  EXPECT_NEAR(*EvaluateAnalyticTask(s, std::vector<double>{0.5}), -(10 + 0.25 + 10), 1e-9);
}

TEST(AnalyticTasks, EllipsoidAndRosenbrock) {
  simloid::Setup s = DefaultSetup();
  s.mutable_task()->set_type("ellipsoid");
  EXPECT_TRUE(IsAnalyticTask("ellipsoid"));
  EXPECT_EQ(*EvaluateAnalyticTask(s, std::vector<double>(10, 0.0)), 0.0);
  // Axis scales 10^(6 i / (n - 1)): 1, 1e3, 1e6 for n = 3.
  EXPECT_DOUBLE_EQ(*EvaluateAnalyticTask(s, std::vector<double>{1, 1, 1}), -(1 + 1e3 + 1e6));
  EXPECT_DOUBLE_EQ(*EvaluateAnalyticTask(s, std::vector<double>{2}), -4.0);
  s.mutable_task()->set_type("rosenbrock");
  EXPECT_TRUE(IsAnalyticTask("rosenbrock"));
  EXPECT_EQ(*EvaluateAnalyticTask(s, std::vector<double>(10, 1.0)), 0.0);  // the optimum
  // At zero only the offset terms count: n - 1 of them.
  EXPECT_DOUBLE_EQ(*EvaluateAnalyticTask(s, std::vector<double>(10, 0.0)), -9.0);
  EXPECT_DOUBLE_EQ(*EvaluateAnalyticTask(s, std::vector<double>{-1, 1}), -4.0);
}

}  // namespace
}  // namespace simloid
