// Tasks (§3.4.4.1, §4.2.3, §4.5): fitness and every abort rule, driven by constructed
// observation sequences (the episode tests cover the same rules with physics).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/setup_loader.h"
#include "worker/tasks/step_rule.h"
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

// task.score_init_phase false (the default): the score counts from BeginScoring (the end of the
// init phase), while the line and circle keep their t = 0 references.
TEST(ForwardTask, ScoresFromBeginScoringAlongTheStartLine) {
  auto task = Make("forward");
  task->Begin(At(0, 0, 0));
  // The init blend lurches 0.15 m forward and 0.05 m aside.
  ASSERT_FALSE(task->Check(At(0, 0.15, 0.05)));
  task->BeginScoring(At(0, 0.15, 0.05));
  EXPECT_NEAR(task->Fitness(At(0, 0.15, 0.05)), 0.0, 1e-12);
  // Walking 0.4 m on from there along the t = 0 line (x) scores 0.4, the lurch not at all.
  EXPECT_NEAR(task->Fitness(At(2, 0.55, 0.05)), 0.4, 1e-12);
  // The line is still the one through the t = 0 feet: 0.21 m off it is off_line, although the
  // robot moved only 0.16 m sideways since scoring began.
  auto reason = task->Check(At(3, 0.6, 0.21));
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "off_line");
}

TEST(TurnTask, ScoresTheTurnSinceBeginScoring) {
  auto task = Make("turn");
  task->Begin(At(0, 0, 0, 0.2, 0));
  // The init blend yaws the robot -55 degrees.
  const double init_yaw = -55 * kPi / 180;
  for (int k = 1; k <= 11; ++k) ASSERT_FALSE(task->Check(At(0, 0, 0, 0.2, init_yaw * k / 11)));
  task->BeginScoring(At(0, 0, 0, 0.2, init_yaw));
  EXPECT_NEAR(task->Fitness(At(0, 0, 0, 0.2, init_yaw)), 0.0, 1e-9);
  // The controller then turns +100 degrees: the score is 100, not |100 - 55| = 45.
  double yaw = init_yaw;
  for (int k = 1; k <= 10; ++k) {
    yaw = init_yaw + 10.0 * k * kPi / 180;
    ASSERT_FALSE(task->Check(At(k * 0.1, 0, 0, 0.2, yaw)));
  }
  EXPECT_NEAR(task->Fitness(At(1, 0, 0, 0.2, yaw)), 100.0, 1e-9);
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

// The stepping rule of the shipped non-thesis setups: 5 mm clearance, 0.5 steps/s, 80 %
// alternation, 10 % slip.
StepRule ShippedStepRule() {
  StepRule r;
  r.set_min_swing_clearance_m(0.005);
  r.set_min_steps_per_second(0.5);
  r.set_min_alternation(0.8);
  r.set_max_slip_fraction(0.1);
  return r;
}

gait::GaitFigures Walk(double clearance_m, double steps_per_second, double alternation,
                       double slip) {
  gait::GaitFigures g;
  for (gait::FootFigures* f : {&g.left, &g.right}) {
    f->median_clearance_m = clearance_m;
    f->steps_per_second = steps_per_second;
    f->slip = slip;
  }
  g.alternation = alternation;
  return g;
}

TEST(StepRule, OffByDefaultAndForEveryBoundAtZero) {
  EXPECT_FALSE(StepRuleActive(DefaultSetup().task().step_rule()));
  EXPECT_FALSE(StepRuleActive(StepRule()));
  EXPECT_EQ(StepFactor(StepRule(), Walk(0, 0, 0, 1)), 1.0);
  StepRule one;
  one.set_max_slip_fraction(0.2);
  EXPECT_TRUE(StepRuleActive(one));
}

TEST(StepRule, AWalkThatMeetsEveryBoundKeepsItsScore) {
  EXPECT_EQ(StepFactor(ShippedStepRule(), Walk(0.011, 1.9, 1.0, 0.1)), 1.0);
}

TEST(StepRule, EachShortfallKeepsTheShareReached) {
  const StepRule rule = ShippedStepRule();
  EXPECT_NEAR(StepFactor(rule, Walk(0.002, 1.9, 1.0, 0.05)), 0.4, 1e-12);   // 2 of 5 mm
  EXPECT_NEAR(StepFactor(rule, Walk(0.010, 0.25, 1.0, 0.05)), 0.5, 1e-12);  // half the steps
  EXPECT_NEAR(StepFactor(rule, Walk(0.010, 1.9, 0.6, 0.05)), 0.75, 1e-12);  // 0.6 of 0.8
  // Slip 55 %: the factor falls linearly from 1 at 10 % to 0 at 100 %.
  EXPECT_NEAR(StepFactor(rule, Walk(0.010, 1.9, 1.0, 0.55)), 0.5, 1e-12);
  // Shortfalls multiply.
  EXPECT_NEAR(StepFactor(rule, Walk(0.0025, 0.25, 1.0, 0.05)), 0.25, 1e-12);
}

TEST(StepRule, TheWorseFootDecides) {
  gait::GaitFigures g = Walk(0.010, 1.9, 1.0, 0.05);
  g.left.median_clearance_m = 0.001;  // the left foot drags
  EXPECT_NEAR(StepFactor(ShippedStepRule(), g), 0.2, 1e-12);
  g = Walk(0.010, 1.9, 1.0, 0.05);
  g.right.slip = 1.0;  // the right foot never lifts
  EXPECT_EQ(StepFactor(ShippedStepRule(), g), 0.0);
}

// The exploits measured on the shipped gaits (docs/gait-figures.md): a skate, a shuffle and a
// spin keep nothing; the steered forward gait keeps most of its distance.
TEST(StepRule, SkateShuffleAndSpinKeepNothing) {
  const StepRule rule = ShippedStepRule();
  gait::GaitFigures skate = Walk(0, 0, 0, 1.0);
  skate.right.median_clearance_m = 0.0006;
  skate.right.steps_per_second = 0.04;
  EXPECT_EQ(StepFactor(rule, skate), 0.0);
  EXPECT_EQ(StepFactor(rule, Walk(0, 0, 0, 1.0)), 0.0);  // the neural shuffle
  gait::GaitFigures spin = Walk(0.0009, 0.7, 0.0, 0.89);
  spin.left = gait::FootFigures{};  // never lifts
  spin.left.slip = 1.0;
  EXPECT_EQ(StepFactor(rule, spin), 0.0);
  gait::GaitFigures steer = Walk(0.0104, 1.9, 1.0, 0.12);
  steer.left.median_clearance_m = 0.0113;
  steer.left.slip = 0.10;
  EXPECT_GT(StepFactor(rule, steer), 0.97);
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
