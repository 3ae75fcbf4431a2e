#pragma once
// A task scores an episode and may end it early (§3.4.4.1): fitness at the end, abort checks
// every physics step. Thread rules: one instance per episode, one thread.
#include <optional>
#include <string>

#include <Eigen/Core>

namespace simloid {

// The state a task observes, filled by the episode runner after every physics step.
struct TaskObservation {
  double time = 0;                // seconds since the controller phase began
  Eigen::Vector3d hip;            // world position of the hip (pelvis body origin), metres
  Eigen::Vector3d feet_midpoint;  // midpoint of both feet centres, metres
  double hip_yaw = 0;  // heading of the hip about world z, radians (unwrapped by the task)
  Eigen::Vector3d forward_axis;  // robot's forward direction (x of the hip) at episode start
  Eigen::Vector3d right_axis;    // robot's right direction at episode start
  Eigen::Vector3d up_axis = Eigen::Vector3d::UnitZ();  // the hip's z axis in the world
};

class Task {
 public:
  virtual ~Task() = default;
  // Called once with the references of the fall, line and circle checks: at t = 0, or at the
  // end of the init phase under task.score_after_init (the first rule).
  virtual void Begin(const TaskObservation& start) = 0;
  // Called once when the score starts counting, after Begin and at or after its time: the
  // score is what the robot achieves from `now` on (task.score_init_phase). A task that never
  // gets the call scores from Begin's references.
  virtual void BeginScoring(const TaskObservation& now) { (void)now; }
  // Called after every physics step; a value names why the episode ends now
  // ("fell", "off_line", "left_circle").
  virtual std::optional<std::string> Check(const TaskObservation& now) = 0;
  // Fitness of the episode so far; an aborted episode scores what it covered until then.
  virtual double Fitness(const TaskObservation& now) const = 0;
};

}  // namespace simloid
