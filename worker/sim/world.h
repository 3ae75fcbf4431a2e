#pragma once
// The simulated world: ODE world + collision space + floor + one robot built from a URDF model,
// with AX-12 servo joints and acceleration boards. This is the only layer that includes ode.h.
//
// Thread rules: ODE keeps global state (its random generator, used by QuickStep to reorder
// constraints). So at most one World steps at a time per process; evo-worker runs parallel
// episodes in separate processes. Each World carries its own generator state into and out of
// ODE around every step, so Worlds whose steps interleave on one thread (evo-worker serve's
// sessions) still each follow their episode seed.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/robot/robot_model.h"

namespace simloid::sim {

struct ServoInfo {
  std::string name;      // URDF joint name, e.g. "r_hip_pitch"
  Eigen::Vector3d axis;  // world axis at the zero pose
  double lower = 0;      // joint stop, radians
  double upper = 0;
};

// One episode's randomized differences from the setup (worker/sim/randomization.h). An empty
// vector leaves that quantity as the setup says.
struct WorldVariation {
  // Per servo.
  std::vector<double> stall_scale;        // factor on the stall torque
  std::vector<double> speed_scale;        // factor on the no-load speed
  std::vector<double> backlash_rad;       // full width, replaces the setup's
  std::vector<double> compliance_margin;  // registers, replace the setup's (AX12)
  std::vector<double> compliance_slope;
  std::vector<double> initial_pose_offset_rad;  // read by the episode runner's init phase
  // Per link (RobotModel::links() order).
  std::vector<double> link_mass_scale;           // factor on mass and inertia
  std::vector<Eigen::Vector3d> link_com_offset;  // metres, link frame
};

class World {
 public:
  // Builds a fresh world from the setup: robot in the zero pose with its lowest point on the
  // floor, servos holding zero, ODE's random generator reseeded from episode_seed.
  static Result<std::unique_ptr<World>> Create(const Setup& setup,
                                               std::shared_ptr<const RobotModel> model,
                                               uint64_t episode_seed,
                                               const WorldVariation& variation = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  int num_servos() const;
  const std::vector<ServoInfo>& servos() const;
  const std::vector<std::string>& servo_names() const;

  // Target angles in radians, servo order; clamped to the joint stops.
  void SetTargets(std::span<const double> targets_rad);
  // Target in AX-12 units (0..1023 over 300 degrees, 512 = 0 rad).
  void SetTargetUnits(int servo, int units);
  // Max Torque / Torque Limit registers (0..1023) of one servo.
  void SetTorqueRegisters(int servo, int max_torque, int torque_limit);
  // Moving Speed register (0..1023, about 0.111 rpm a unit; 0 = no limit but the motor's own
  // no-load speed), docs/reference/bioloid.md §2.
  void SetMovingSpeedRegister(int servo, int units);

  // One full step: servo PID -> motor velocity and force, friction, collisions and contacts,
  // world step, sensor update.
  void Step();
  // The same bodies, joints and contacts without servo model and sensors: the benchmark's
  // baseline. Motors keep their last settings.
  void StepPhysicsOnly();

  double time() const;
  uint64_t steps() const;
  // A NaN or absurd state (physics blow-up): the episode ends as "unstable".
  bool Unstable() const;

  // Readouts as the real robot reports them (table 3.1).
  double present_position_rad(int servo) const;  // quantized to 1024 steps over 300 degrees
  int present_position_units(int servo) const;
  double present_speed_rad_s(int servo) const;
  double present_load(int servo) const;  // -1..1 of the torque limit
  // The motor's torque on the joint in the last step (N·m; gear friction and rotor inertia
  // excluded), and whether it was at its bound (AX12: the compliance ramp's top, the
  // torque-speed line; IDEAL: the flat cap).
  double motor_torque(int servo) const;
  bool torque_saturated(int servo) const;
  // Simulation-only truth.
  double angle_rad(int servo) const;               // unquantized
  double target_rad(int servo) const;              // after clamping
  std::span<const double> accelerometers() const;  // 2 per board, -1..1, 1.0 = 11.72 m/s^2
  int num_accelerometer_boards() const;
  Eigen::Vector3d hip_position() const;  // pelvis body origin, world frame
  Eigen::Matrix3d hip_rotation() const;
  Eigen::Vector3d hip_angular_velocity() const;  // pelvis, rad/s, world frame
  Eigen::Vector3d feet_midpoint() const;         // midpoint of both feet centres
  bool left_foot_contact() const;
  bool right_foot_contact() const;
  // A foot's sole for the gait figures (worker/gait): the centre of the sole (the foot's lowest
  // box, as feet_midpoint() picks it) and its heading, and the world z of the lowest point of
  // any of the foot's collision shapes. Read from the bodies' poses; changes nothing.
  struct Sole {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    double yaw = 0;       // rad, of the sole box's x axis about world z
    double lowest_z = 0;  // m; loaded soles sit below 0 (soft contact)
  };
  Sole left_sole() const;
  Sole right_sole() const;
  Eigen::Vector3d center_of_mass() const;
  double shoulder_height() const;  // mean height of the shoulder pitch axes

  // Inspection (tests, tools). Link poses come from their (possibly welded) ODE body.
  const RobotModel& model() const;
  int num_bodies() const;                        // ODE bodies after welding
  int num_geoms() const;                         // robot geoms (floor excluded)
  Eigen::Isometry3d link_pose(int link) const;   // link frame in the world
  int servo_index(std::string_view name) const;  // -1 when absent
  double motor_torque_limit(int servo) const;    // N·m after both torque registers
  // Every body's position, quaternion, linear and angular velocity (13 doubles per body), in
  // body order: the determinism tests compare these bits.
  std::vector<double> StateVector() const;
  // The rough floor's obstacles (empty on a flat floor), in creation order.
  struct FloorBox {
    Eigen::Vector3d center;
    Eigen::Vector3d size;
    double yaw = 0;
  };
  const std::vector<FloorBox>& floor_boxes() const;
  // Contact joints created in the last step (robot against floor and obstacles).
  int num_contacts() const;

  // For tests and tools, never the episode: adds a world-frame force and torque on the body that
  // holds `link` (at that body's centre of mass; a welded link shares its body's) for the next
  // Step() or StepPhysicsOnly() only, as ODE clears its force accumulators after each step.
  // Lets the contact tests push a lone box through the same collision callback and surface as
  // the robot's. Unused, it changes nothing. The world link (no body) is ignored.
  void AddLinkForce(int link, const Eigen::Vector3d& force, const Eigen::Vector3d& torque);

 private:
  World();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace simloid::sim
