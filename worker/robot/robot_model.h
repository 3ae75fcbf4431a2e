#pragma once
// An immutable robot description parsed from URDF: links with mass and collision shapes, the
// joint tree, the servo list and the acceleration boards. No ODE here: World builds its bodies
// from it. The master reads only the servo order, with common/genome/servo_names.h, which must
// give the order servos() gives (tests/common/genome/servo_names_test.cc holds them to it).
//
// Supported URDF: <link> with <inertial> (origin, mass, inertia) and any number of <collision>
// of <box>, <cylinder> (along local z, as in URDF and ODE) or <sphere>; <joint> of type revolute
// (with <limit lower upper>) or fixed. A massless link named "world" may be the root: joints
// from it fix their child to the environment (test rigs).
//
// URDFs as ROS writes them: <transmission>, <gazebo>, <material>, <ros2_control> and <visual>
// are skipped, each kind with one line in notes(). A link without <inertial> is a frame, not a
// body: on a fixed joint it is merged into the body it is fixed to (its shapes, child joints
// and accel_* board move along at their fixed offsets); a massless root (base_link) hands the
// root role to the one body fixed to it; a massless link on a revolute joint is an error.
// Mesh collision geometry is an error naming the link (meshes are not read).
//
// Why not Debian's liburdfdom (the ROS reference parser): it reports errors through
// console_bridge without file lines and returns no model, accepts non-physical inertia and
// unknown elements silently, and knows nothing of massless-frame merging or accel_* boards, so
// this reader would still need its own pass over the XML. tinyxml2 gives each element's line,
// which every error here names.
//
// Conventions read from the file:
//   servos         = revolute joints, in file order (servo index i is the i-th revolute joint);
//   accelerometers = links named accel_* whose parent joint is fixed; the link's local x and y
//                    are the board's two sensor axes (reading = proper acceleration on them).
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/status.h"

namespace simloid::sim {

struct Shape {
  enum class Type { kBox, kCylinder, kSphere };
  Type type = Type::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();            // box edge lengths
  double radius = 0;                                         // cylinder, sphere
  double length = 0;                                         // cylinder, along local z
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the link frame
};

struct Link {
  std::string name;
  bool is_world = false;  // the environment; has no mass and no shapes
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the CoM, link-frame axes
  std::vector<Shape> collisions;
  int parent_joint = -1;  // -1 for the root
  std::vector<int> child_joints;
};

struct Joint {
  enum class Type { kRevolute, kFixed };
  std::string name;
  Type type = Type::kFixed;
  int parent = -1;  // link indices
  int child = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame in the parent frame at 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();           // unit, in the child (joint) frame
  double lower = 0;                                          // revolute only, radians
  double upper = 0;
  double effort = 0;  // informational: the servo model takes torque from the setup
  double velocity = 0;
  int servo = -1;  // index into servos(), revolute only
};

struct Servo {
  std::string name;
  int joint = -1;
  Eigen::Vector3d axis;  // in the child link frame
  double lower = 0;
  double upper = 0;
};

struct AccelBoard {
  std::string name;
  int link = -1;
  // The board's frame in the link frame: the identity unless the board was a massless frame
  // merged into that link.
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
};

class RobotModel {
 public:
  const std::string& path() const { return path_; }
  const std::string& name() const { return name_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const std::vector<Servo>& servos() const { return servos_; }
  const std::vector<AccelBoard>& accelerometers() const { return boards_; }
  int num_servos() const { return static_cast<int>(servos_.size()); }
  int root_link() const { return root_; }
  // Links ordered parents before children (starting at the root).
  const std::vector<int>& link_order() const { return order_; }
  double total_mass() const { return total_mass_; }
  // What the loader skipped or merged, one line per kind ("skipped 18 <transmission> ...");
  // the programs print them once, the library has no logger.
  const std::vector<std::string>& notes() const { return notes_; }
  int num_links_with_mass() const;
  int num_collision_shapes() const;

  // -1 when absent.
  int FindLink(std::string_view name) const;
  int FindJoint(std::string_view name) const;
  int FindServo(std::string_view name) const;

  // World pose of every link with the root at `root_pose` and the given servo angles (servo
  // order; REQUIRES: angles.size() == num_servos()). Angles are not clamped to the limits.
  std::vector<Eigen::Isometry3d> LinkPoses(
      std::span<const double> servo_angles,
      const Eigen::Isometry3d& root_pose = Eigen::Isometry3d::Identity()) const;
  // Zero pose standing: root placed so that the lowest collision point is at z = 0 (a model
  // whose root is the "world" link keeps its URDF placement).
  std::vector<Eigen::Isometry3d> StandingZeroPose() const;
  // Lowest z of all collision shapes for these link poses (+inf without shapes).
  double LowestPoint(const std::vector<Eigen::Isometry3d>& poses) const;
  Eigen::Vector3d CenterOfMass(const std::vector<Eigen::Isometry3d>& poses) const;
  // Mean z of the l_/r_shoulder_pitch joint axes in the standing zero pose; NaN without them.
  double ShoulderHeight() const;

 private:
  friend Result<std::shared_ptr<const RobotModel>> LoadRobotModel(const std::string& urdf_path);
  friend Result<std::shared_ptr<const RobotModel>> ParseRobotModel(const std::string& text,
                                                                   const std::string& origin);
  std::string path_;
  std::string name_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<Servo> servos_;
  std::vector<AccelBoard> boards_;
  std::vector<int> order_;
  std::vector<std::string> notes_;
  int root_ = -1;
  // The root body's pose in a massless root frame that was folded away (has_root_frame_).
  Eigen::Isometry3d root_frame_ = Eigen::Isometry3d::Identity();
  bool has_root_frame_ = false;
  double total_mass_ = 0;
};

// Loads and validates a URDF file. Errors read "FILE:LINE: <element name="...">: what is wrong".
Result<std::shared_ptr<const RobotModel>> LoadRobotModel(const std::string& urdf_path);
// The same from text; `origin` stands for the file name in messages (tests, network).
Result<std::shared_ptr<const RobotModel>> ParseRobotModel(const std::string& text,
                                                          const std::string& origin);

}  // namespace simloid::sim
