// Gait figures from hand-made traces: each test builds the samples a known motion would give
// and checks the figure it is about, so a wrong rule (no hysteresis, clearance from z = 0,
// slip from the whole path) fails here first.
#include "worker/gait/gait_tracker.h"

#include <cmath>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>

namespace simloid::gait {
namespace {

constexpr double kDt = 0.01;
constexpr double kBin = GaitConstants::kHeightBinM;  // histogram medians are bin centres

// A trace builder: `at(step)` sets each sample; init_steps samples are the init phase.
struct Trace {
  int steps = 1000;
  int init_steps = 0;
  std::function<void(int, GaitSample&)> at;

  GaitFigures Run() const {
    GaitTracker t;
    for (int i = 0; i <= steps; ++i) {
      GaitSample s;
      s.time = i * kDt;
      s.controller_phase = i > init_steps;
      s.hip_height = 0.2;
      s.left.contact = s.right.contact = true;
      s.left.sole_xy = {0, 0.03};
      s.right.sole_xy = {0, -0.03};
      at(i, s);
      s.midpoint_xy = 0.5 * (s.left.sole_xy + s.right.sole_xy);
      t.Add(s);
    }
    return t.Figures();
  }
};

// A walk: a 1 s cycle, left swings in [0.1, 0.4) s, right in [0.6, 0.9) s, each sole rising
// `lift` on a sine arch and moving 5 cm forward; both start with an x of 0.
void Walk(int i, GaitSample& s, double lift, double stance_z) {
  const double t = i * kDt;
  const double phase = std::fmod(t, 1.0);
  const int cycle = static_cast<int>(std::floor(t));
  auto foot = [&](FootSample& f, double start) {
    const double u = (phase - start) / 0.3;  // 0..1 in the swing
    const bool swing = u >= 0 && u < 1;
    f.contact = !swing;
    f.lowest_z = swing ? stance_z + lift * std::sin(std::numbers::pi * u) : stance_z;
    const double done = cycle * 0.05 + (u >= 1 ? 0.05 : 0) + (swing ? 0.05 * u : 0);
    f.sole_xy.x() = done;
  };
  foot(s.left, 0.1);
  foot(s.right, 0.6);
}

TEST(GaitTracker, CleanAlternatingWalk) {
  Trace trace{
      .steps = 1000, .init_steps = 0, .at = [](int i, GaitSample& s) { Walk(i, s, 0.02, -0.001); }};
  const GaitFigures g = trace.Run();
  EXPECT_EQ(g.left.touchdowns, 10);
  EXPECT_EQ(g.right.touchdowns, 10);
  EXPECT_EQ(g.touchdowns, 20);
  EXPECT_DOUBLE_EQ(g.alternation, 1.0);
  EXPECT_NEAR(g.left.steps_per_second, 1.0, 1e-9);
  EXPECT_NEAR(g.controller_seconds, 10.0, 1e-9);
  // The arch's peak is 20 mm above stance at the samples' resolution (30 samples a swing).
  EXPECT_NEAR(g.left.median_clearance_m, 0.02 * std::sin(std::numbers::pi * 15 / 30), 2 * kBin);
  EXPECT_NEAR(g.right.max_clearance_m, 0.02, 2 * kBin);
  EXPECT_NEAR(g.left.max_lift_m, 0.02, 2 * kBin);
  EXPECT_NEAR(g.left.stance_height_m, -0.001, kBin);
  // The soles moved only in swing: no slip.
  EXPECT_NEAR(g.left.slip, 0.0, 1e-12);
  EXPECT_NEAR(g.right.stance_yaw_deg, 0.0, 1e-12);
  // Each foot is in the air 0.3 s of 1 s: both down 0.4 s of every cycle.
  EXPECT_NEAR(g.double_support, 0.4, 0.011);
}

TEST(GaitTracker, RepeatedFootIsNotAlternation) {
  // Only the left foot steps: every touchdown after the first repeats the same foot.
  Trace trace{.steps = 1000, .at = [](int i, GaitSample& s) {
                Walk(i, s, 0.02, 0);
                s.right.contact = true;
                s.right.lowest_z = 0;
                s.right.sole_xy.x() = 0;
              }};
  const GaitFigures g = trace.Run();
  EXPECT_EQ(g.left.touchdowns, 10);
  EXPECT_EQ(g.right.touchdowns, 0);
  EXPECT_DOUBLE_EQ(g.alternation, 0.0);
  EXPECT_DOUBLE_EQ(g.right.median_clearance_m, 0.0);
}

TEST(GaitTracker, ShuffleWhoseSolesNeverLeaveContact) {
  // Both soles glide forward 0.1 m/s without a lift: no touchdown, all travel is slip.
  Trace trace{.steps = 1000, .at = [](int i, GaitSample& s) {
                s.left.sole_xy.x() = s.right.sole_xy.x() = 0.001 * i;
                s.left.lowest_z = s.right.lowest_z = -0.002;
              }};
  const GaitFigures g = trace.Run();
  EXPECT_EQ(g.touchdowns, 0);
  EXPECT_DOUBLE_EQ(g.left.median_clearance_m, 0.0);
  EXPECT_DOUBLE_EQ(g.right.max_clearance_m, 0.0);
  EXPECT_NEAR(g.left.max_lift_m, 0.0, kBin);
  EXPECT_DOUBLE_EQ(g.left.steps_per_second, 0.0);
  EXPECT_NEAR(g.left.slip, 1.0, 1e-12);
  EXPECT_NEAR(g.double_support, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.alternation, 0.0);
}

TEST(GaitTracker, FlickerShorterThanTheAirTimeIsNoStep) {
  // The left flag goes off for 2 samples every 5 (20 ms gaps, as a loaded sole's does), the
  // sole rising 0.3 mm; never long enough to be in the air.
  Trace flicker{.steps = 1000, .at = [](int i, GaitSample& s) {
                  const bool off = i % 5 >= 3;
                  s.left.contact = !off;
                  s.left.lowest_z = off ? 0.0003 : 0;
                }};
  const GaitFigures g = flicker.Run();
  EXPECT_EQ(g.left.touchdowns, 0);
  EXPECT_DOUBLE_EQ(g.left.median_clearance_m, 0.0);
  EXPECT_NEAR(g.left.max_lift_m, 0.0003, 2 * kBin);  // it rose, but never stepped
  EXPECT_NEAR(g.double_support, 1.0, 1e-12);
  // Off for 4 samples (40 ms from the last flag-on), on for 16: now each gap is a step.
  Trace longer{.steps = 1000, .at = [](int i, GaitSample& s) {
                 const bool off = i % 20 >= 16;
                 s.left.contact = !off;
                 s.left.lowest_z = off ? 0.005 : 0;
               }};
  const GaitFigures h = longer.Run();
  // 50 gaps; the landing after the last one, at t = 10 s, has not lasted kStanceSeconds.
  EXPECT_EQ(h.left.touchdowns, 49);
  EXPECT_EQ(h.left.scuffs, 0);
  EXPECT_NEAR(h.left.median_clearance_m, 0.005, 2 * kBin);
}

TEST(GaitTracker, ATapInTheSwingIsAScuffNotAStep) {
  // The walk, with the left sole tapping the floor for 40 ms in the middle of each swing: the
  // swing is one step (a landing must last kStanceSeconds), the taps are scuffs.
  Trace trace{.steps = 1000, .at = [](int i, GaitSample& s) {
                Walk(i, s, 0.02, 0);
                const double phase = std::fmod(i * kDt, 1.0);
                if (phase > 0.225 && phase < 0.265) s.left.contact = true;
              }};
  const GaitFigures g = trace.Run();
  EXPECT_EQ(g.left.touchdowns, 10);
  EXPECT_EQ(g.left.scuffs, 10);
  EXPECT_EQ(g.right.scuffs, 0);
  EXPECT_DOUBLE_EQ(g.alternation, 1.0);
  EXPECT_NEAR(g.left.median_clearance_m, 0.02, 2 * kBin);
}

TEST(GaitTracker, SlidingWhileInContactIsSlip) {
  // Right foot: 1 s cycles, 0.3 s swing moving 3 cm, then 0.7 s of stance sliding 1 cm.
  Trace trace{.steps = 1000, .at = [](int i, GaitSample& s) {
                const double t = i * kDt;
                const double phase = std::fmod(t, 1.0);
                const int cycle = static_cast<int>(std::floor(t));
                const bool swing = phase >= 0.1 && phase < 0.4;
                double x = cycle * 0.04;
                if (phase >= 0.1) x += 0.03 * std::min(1.0, (phase - 0.1) / 0.3);
                if (phase >= 0.4) x += 0.01 * (phase - 0.4) / 0.6;
                s.right.contact = !swing;
                s.right.lowest_z = swing ? 0.01 : 0;
                s.right.sole_xy.x() = x;
              }};
  const GaitFigures g = trace.Run();
  EXPECT_EQ(g.right.touchdowns, 10);
  // 1 cm of the 4 cm a cycle was made on the floor.
  EXPECT_NEAR(g.right.slip, 0.25, 0.01);
  EXPECT_NEAR(g.left.slip, 0.0, 1e-12);  // it never moved
}

TEST(GaitTracker, ClearanceIsMeasuredFromTheLoadedSoleNotFromTheFloorPlane) {
  // The loaded sole sits 3 mm below z = 0 and its swing peaks 2 mm above z = 0: a 5 mm lift.
  Trace trace{.steps = 1000, .at = [](int i, GaitSample& s) { Walk(i, s, 0.005, -0.003); }};
  const GaitFigures g = trace.Run();
  EXPECT_NEAR(g.left.stance_height_m, -0.003, kBin);
  EXPECT_DOUBLE_EQ(g.left.deepest_m, -0.003);
  EXPECT_NEAR(g.left.max_clearance_m, 0.005, 2 * kBin);
  EXPECT_NEAR(g.right.median_clearance_m, 0.005, 2 * kBin);
  EXPECT_EQ(g.touchdowns, 20);
}

TEST(GaitTracker, SpinInDoubleSupportIsStanceYaw) {
  // Both soles turn 90 degrees a second about the midpoint without lifting, for 4 s.
  Trace trace{.steps = 400, .at = [](int i, GaitSample& s) {
                const double a = 0.5 * std::numbers::pi * i * kDt;
                s.left.sole_yaw = s.right.sole_yaw = std::remainder(a, 2 * std::numbers::pi);
                s.left.sole_xy = {-0.03 * std::sin(a), 0.03 * std::cos(a)};
                s.right.sole_xy = -s.left.sole_xy;
                s.pelvis_yaw = s.left.sole_yaw;
              }};
  const GaitFigures g = trace.Run();
  EXPECT_EQ(g.touchdowns, 0);
  // Wrapping at +-180 degrees does not break the sum.
  EXPECT_NEAR(g.left.stance_yaw_deg, 360.0, 1e-6);
  EXPECT_NEAR(g.right.stance_yaw_deg, 360.0, 1e-6);
  EXPECT_NEAR(g.double_support, 1.0, 1e-12);
  EXPECT_NEAR(g.left.slip, 1.0, 1e-12);
}

TEST(GaitTracker, InitPhaseDisplacementYawAndBody) {
  // A 1 s init phase in which the robot lurches 4 cm forward and turns 10 degrees, then stands;
  // the hip drops 2 cm at t = 1.5 s and the pelvis tilts 20 degrees.
  Trace trace{.steps = 300, .init_steps = 100, .at = [](int i, GaitSample& s) {
                const double u = std::min(1.0, i / 100.0);
                s.left.sole_xy.x() = s.right.sole_xy.x() = 0.04 * u;
                s.pelvis_yaw = 10 * std::numbers::pi / 180 * u;
                if (i == 150) {
                  s.hip_height = 0.18;
                  const double tilt = 20 * std::numbers::pi / 180;
                  s.up_axis = {std::sin(tilt), 0, std::cos(tilt)};
                }
              }};
  const GaitFigures g = trace.Run();
  EXPECT_NEAR(g.init_displacement_m, 0.04, 1e-12);
  EXPECT_NEAR(g.init_yaw_deg, 10.0, 1e-9);
  EXPECT_NEAR(g.max_hip_drop_m, 0.02, 1e-12);
  EXPECT_NEAR(g.max_tilt_deg, 20.0, 1e-9);
  EXPECT_NEAR(g.controller_seconds, 2.0, 1e-9);
  // The init phase's travel is not the controller phase's slip.
  EXPECT_DOUBLE_EQ(g.left.slip, 0.0);
}

TEST(GaitTracker, MeanAndMedianOverEpisodes) {
  GaitFigures a, b, c;
  a.left.touchdowns = 10;
  b.left.touchdowns = 20;
  c.left.touchdowns = 60;
  a.alternation = 1.0;
  b.alternation = 0.5;
  c.alternation = 0.0;
  const GaitFigures mean = MeanGaitFigures({a, b, c});
  EXPECT_EQ(mean.left.touchdowns, 30);
  EXPECT_DOUBLE_EQ(mean.alternation, 0.5);
  const GaitFigures median = MedianGaitFigures({a, b, c});
  EXPECT_EQ(median.left.touchdowns, 20);
  EXPECT_DOUBLE_EQ(median.alternation, 0.5);
  EXPECT_EQ(MedianGaitFigures({a, c}).left.touchdowns, 35);
  EXPECT_EQ(MeanGaitFigures({}).touchdowns, 0);
}

}  // namespace
}  // namespace simloid::gait
