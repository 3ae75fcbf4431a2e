#pragma once
// The stepping core of an episode, exposed so `evo-worker bench` can time the same loop that
// RunEpisode runs. Construction does all allocation; Step() is the hot path.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/controllers/controller.h"
#include "worker/episode/episode.h"
#include "worker/sim/randomization.h"
#include "worker/sim/world.h"
#include "worker/tasks/task.h"

namespace simloid {

// The parsed robot model of setup.robot.model, shared between episodes of one process (models
// are immutable, and parsing the URDF for every episode would be wasted work).
Result<std::shared_ptr<const sim::RobotModel>> RobotModelForSetup(const Setup& setup);

class EpisodeRunner {
 public:
  // REQUIRES: setup.task.type is a physics task (not IsAnalyticTask).
  static Result<std::unique_ptr<EpisodeRunner>> Create(const Setup& setup,
                                                       std::span<const double> genome,
                                                       uint64_t episode_seed);
  // The same episode with a controller of the caller's (evo-worker serve: one driven over a
  // socket), built once the world exists so it can size itself to the robot. `episode_setup` is
  // the setup with this episode's world drawn (randomization can set controller fields).
  using ControllerFactory = std::function<Result<std::unique_ptr<Controller>>(
      const Setup& episode_setup, const sim::World& world)>;
  static Result<std::unique_ptr<EpisodeRunner>> Create(const Setup& setup, uint64_t episode_seed,
                                                       const ControllerFactory& make_controller);

  // Asks the controller for its output at t = 0, the start pose the init phase blends to
  // (§4.2.3). The first Step() does it when nobody did; a caller that drives the controller
  // from outside calls it itself, so every Compute call happens at a point it can see.
  void Start();
  bool started() const { return started_; }

  // Advances one physics step (init phase or controller phase). Returns false once the episode
  // is over: time is up, the task aborted it or the physics became unstable.
  bool Step();

  // True when the next Step() calls the controller's Compute (after Start(), in the controller
  // phase, every update period), with the inputs the world shows now and controller_time().
  bool controller_due() const;
  double controller_time() const;
  // What the controller's next Compute call gets, read from the world once per physics step:
  // a controller outside the process is sent exactly these values.
  const ControllerInputs& controller_inputs();
  bool done() const { return done_; }
  // The wall-clock guard against pathological genomes; an external controller's thinking time
  // is not the simulation's, so evo-worker serve turns it off (0).
  void set_wall_limit_seconds(double seconds) { wall_limit_seconds_ = seconds; }

  // Result so far; call after Step() returned false for the final one.
  EpisodeResult result() const;

  sim::World& world() { return *world_; }
  bool in_init_phase() const { return step_ < init_steps_; }
  std::span<const double> targets() const { return targets_; }

  // Writes the trace header / the current step's row (see EpisodeOptions::trace).
  void WriteTraceHeader(std::ostream& out) const;
  void WriteTraceRow(std::ostream& out) const;

 private:
  EpisodeRunner() = default;
  TaskObservation Observe() const;
  void UpdateController();
  void SendTargets();
  void AccumulateCost();
  void TrackGait();

  Setup setup_;
  std::shared_ptr<const sim::RobotModel> model_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<Task> task_;

  uint64_t step_ = 0;
  uint64_t init_steps_ = 0;
  uint64_t total_steps_ = 0;
  // Controller updates every this many physics steps (1 = every step).
  uint64_t controller_every_ = 1;
  double step_seconds_ = 0;

  std::vector<double> start_pose_;
  std::vector<double> targets_;
  std::vector<double> positions_;
  ControllerInputs inputs_;
  bool inputs_fresh_ = false;
  bool started_ = false;
  // Randomized worlds: where the init blend starts, sensor noise, and the targets in flight
  // (latency: the servos get what the controller sent this many steps ago).
  std::vector<double> init_offset_;
  std::vector<double> accel_;  // this step's readouts, noise included
  sim::SensorNoise noise_;
  double heading_rad_ = 0;       // the gyro's integral since t = 0 (ControllerInputs::heading_rad)
  bool integrate_gyro_ = false;  // the controller reads_heading()
  void IntegrateGyro();
  std::vector<std::vector<double>> in_flight_;
  size_t in_flight_next_ = 0;
  bool score_after_init_ = false;
  // The score counts from t = 0 (task.score_init_phase, or no init phase); else it is 0 until
  // the init phase ends and counts from there.
  bool scoring_ = false;
  bool step_rule_active_ = false;  // task.step_rule has a bound and the task is locomotion
  // Cost accumulators (EpisodeResult).
  double peak_power_ = 0, energy_ = 0;
  uint64_t saturated_steps_ = 0, servo_steps_ = 0;
  Eigen::Vector3d start_feet_ = Eigen::Vector3d::Zero();
  double weight_n_ = 0;
  double energy_penalty_ = 0;
  gait::GaitTracker gait_;  // fed after every step (and at t = 0); reads the world only
  bool weight_aborted_by_time_ = false;
  bool done_ = false;
  bool aborted_ = false;
  std::string abort_reason_;
  double fitness_ = 0;
  std::chrono::steady_clock::time_point wall_start_;
  double wall_limit_seconds_ = 0;
};

}  // namespace simloid
