#include "worker/tasks/locomotion_tasks.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace simloid {
namespace {

// Horizontal unit vector of `v`; falls back to world x for a vertical or zero axis, so a robot
// that starts lying on its face still gets a well-defined line instead of NaNs.
Eigen::Vector2d Horizontal(const Eigen::Vector3d& v) {
  Eigen::Vector2d h(v.x(), v.y());
  const double n = h.norm();
  return n > 1e-12 ? Eigen::Vector2d(h / n) : Eigen::Vector2d(1, 0);
}

Eigen::Vector2d Xy(const Eigen::Vector3d& v) { return {v.x(), v.y()}; }

// Angle difference wrapped to [-pi, pi).
double WrapAngle(double a) {
  constexpr double kTwoPi = 2 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - std::numbers::pi;
}

// Every physics task shares the fall rule (§4.2.3: hip z fall_drop_m below its start).
class FallingTask : public Task {
 public:
  explicit FallingTask(const TaskParams& params) : params_(params) {}
  void Begin(const TaskObservation& start) override {
    start_ = start;
    OnBegin(start);
  }
  std::optional<std::string> Check(const TaskObservation& now) override {
    if (now.hip.z() < start_.hip.z() - params_.fall_drop_m()) return std::string("fell");
    // A robot folded at the hip or lying on its side can keep its pelvis within fall_drop_m
    // (a limp AX12 robot jackknifes, pelvis 77 mm down): tilting the hip this far from its
    // t = 0 attitude is a fall too. Off under the first rules (score_after_init).
    if (params_.fall_tilt_rad() > 0 && !params_.score_after_init() &&
        std::acos(std::clamp(now.up_axis.dot(start_.up_axis), -1.0, 1.0)) > params_.fall_tilt_rad())
      return std::string("fell");
    return OnCheck(now);
  }

 protected:
  virtual void OnBegin(const TaskObservation&) {}
  virtual std::optional<std::string> OnCheck(const TaskObservation&) { return std::nullopt; }
  const TaskParams params_;
  TaskObservation start_;
};

class StandTask : public FallingTask {
 public:
  using FallingTask::FallingTask;
  double Fitness(const TaskObservation& now) const override { return now.time - start_.time; }
};

class LineTask : public FallingTask {
 public:
  LineTask(const TaskParams& params, bool right) : FallingTask(params), right_(right) {}
  double Fitness(const TaskObservation& now) const override {
    // Along the t = 0 line, from where scoring began (the end of the init phase by default).
    const double along = (Xy(now.feet_midpoint) - score_origin_).dot(direction_);
    // Without a penalty the bits are the thesis's fitness, whatever max_off_ holds.
    if (params_.deviation_penalty_per_m() == 0) return along;
    return along - params_.deviation_penalty_per_m() * max_off_;
  }

 private:
  void OnBegin(const TaskObservation& start) override {
    direction_ = Horizontal(right_ ? start.right_axis : start.forward_axis);
    score_origin_ = Xy(start.feet_midpoint);
    max_off_ = 0;
  }
  void BeginScoring(const TaskObservation& now) override { score_origin_ = Xy(now.feet_midpoint); }
  std::optional<std::string> OnCheck(const TaskObservation& now) override {
    const Eigen::Vector2d d = Xy(now.hip) - Xy(start_.hip);
    // Perpendicular distance: the 2-D cross product with the unit direction.
    const double off = std::abs(d.x() * direction_.y() - d.y() * direction_.x());
    max_off_ = std::max(max_off_, off);
    if (off > params_.max_deviation_m()) return std::string("off_line");
    return std::nullopt;
  }

  bool right_;
  Eigen::Vector2d direction_{1, 0};
  Eigen::Vector2d score_origin_{0, 0};
  double max_off_ = 0;  // metres, the largest perpendicular distance so far
};

class TurnTask : public FallingTask {
 public:
  using FallingTask::FallingTask;
  double Fitness(const TaskObservation& now) const override {
    return std::abs(turned_ + WrapAngle(now.hip_yaw - last_yaw_) - turned_before_scoring_) * 180.0 /
           std::numbers::pi;
  }
  void BeginScoring(const TaskObservation& now) override {
    turned_before_scoring_ = turned_ + WrapAngle(now.hip_yaw - last_yaw_);
  }

 private:
  void OnBegin(const TaskObservation& start) override {
    turned_ = 0;
    turned_before_scoring_ = 0;
    last_yaw_ = start.hip_yaw;
  }
  // Yaw is unwrapped here, every physics step: the hip turns far less than half a turn per step.
  std::optional<std::string> OnCheck(const TaskObservation& now) override {
    turned_ += WrapAngle(now.hip_yaw - last_yaw_);
    last_yaw_ = now.hip_yaw;
    if ((Xy(now.hip) - Xy(start_.hip)).norm() > params_.max_deviation_m())
      return std::string("left_circle");
    return std::nullopt;
  }

  double turned_ = 0;                 // radians, signed
  double turned_before_scoring_ = 0;  // radians, signed: the init phase's turn by default
  double last_yaw_ = 0;
};

}  // namespace

std::unique_ptr<Task> MakeStandTask(const TaskParams& params) {
  return std::make_unique<StandTask>(params);
}
std::unique_ptr<Task> MakeLineTask(const TaskParams& params, bool right) {
  return std::make_unique<LineTask>(params, right);
}
std::unique_ptr<Task> MakeTurnTask(const TaskParams& params) {
  return std::make_unique<TurnTask>(params);
}

}  // namespace simloid
