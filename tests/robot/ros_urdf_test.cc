// URDFs as the ROS ecosystem writes them (issue 13, item 0): extra elements skipped with one
// note per kind, massless frames merged into the body they are fixed to, clear errors for what
// cannot be simulated (a massless moving link, mesh collisions).
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "worker/robot/robot_model.h"

namespace simloid::sim {
namespace {

const std::string kRosStyle =
    std::string(SIMLOID_SOURCE_DIR) + "/tests/robot/data/ros_style_robot.urdf";

std::string ErrorOf(const std::string& urdf) {
  auto m = ParseRobotModel(urdf, "ros.urdf");
  return m.ok() ? std::string("(loaded)") : m.error().message;
}

std::string Inertial(double mass = 1) {
  return "<inertial><mass value=\"" + std::to_string(mass) +
         "\"/><inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\"/></inertial>";
}

bool HasNote(const RobotModel& m, const std::string& part) {
  for (const auto& n : m.notes())
    if (n.find(part) != std::string::npos) return true;
  return false;
}

TEST(RosUrdf, ExtraElementsAreSkippedWithOneNotePerKind) {
  auto m = LoadRobotModel(kRosStyle);
  ASSERT_TRUE(m.ok()) << m.error().message;
  const RobotModel& r = **m;
  EXPECT_TRUE(HasNote(r, "skipped 2 <transmission> element(s)"));
  EXPECT_TRUE(HasNote(r, "skipped 2 <gazebo> element(s)"));
  EXPECT_TRUE(HasNote(r, "skipped 2 <material> element(s)"));
  EXPECT_TRUE(HasNote(r, "skipped 1 <ros2_control> element(s)"));
  EXPECT_TRUE(HasNote(r, "skipped 4 <visual> element(s)"));
  // One line per kind, plus the merge line.
  EXPECT_EQ(r.notes().size(), 6u);
  for (const auto& n : r.notes()) EXPECT_EQ(n.find('\n'), std::string::npos) << n;
}

TEST(RosUrdf, MasslessFramesMergeIntoTheirBody) {
  auto m = LoadRobotModel(kRosStyle);
  ASSERT_TRUE(m.ok()) << m.error().message;
  const RobotModel& r = **m;
  EXPECT_TRUE(HasNote(r,
                      "merged 4 massless link(s) on fixed joints into the body they are "
                      "fixed to: base_link, accel_imu, camera_link, camera_optical_frame"));
  // Bodies only: the torso (root now) and the two arms.
  ASSERT_EQ(r.links().size(), 3u);
  EXPECT_EQ(r.links()[r.root_link()].name, "torso");
  EXPECT_EQ(r.FindLink("base_link"), -1);
  EXPECT_EQ(r.joints().size(), 2u);
  ASSERT_EQ(r.num_servos(), 2);
  EXPECT_EQ(r.servos()[0].name, "l_arm_joint");
  EXPECT_EQ(r.servos()[1].name, "r_arm_joint");
  EXPECT_NEAR(r.total_mass(), 1.1, 1e-12);

  // The camera's box rides on the torso at the camera frame's offset.
  const Link& torso = r.links()[r.root_link()];
  ASSERT_EQ(torso.collisions.size(), 2u);
  EXPECT_TRUE(torso.collisions[1].origin.translation().isApprox(Eigen::Vector3d(0.1, 0, 0.005)));
  EXPECT_TRUE(torso.collisions[1].size.isApprox(Eigen::Vector3d(0.02, 0.04, 0.02)));

  // The folded-away base_link still defines the root's placement: the torso is yawed 90
  // degrees and 2.5 cm up in it, so with the root frame at the origin the torso is there.
  std::vector<double> zeros(2, 0.0);
  const auto poses = r.LinkPoses(zeros);
  const Eigen::Isometry3d& t = poses[r.root_link()];
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(0, 0, 0.025)));
  EXPECT_TRUE((t.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // Standing: the slab's bottom on the floor.
  EXPECT_NEAR(r.StandingZeroPose()[r.root_link()].translation().z(), 0.025, 1e-12);
}

TEST(RosUrdf, MasslessBoardKeepsItsFrameOnTheBody) {
  auto m = LoadRobotModel(kRosStyle);
  ASSERT_TRUE(m.ok()) << m.error().message;
  const RobotModel& r = **m;
  ASSERT_EQ(r.accelerometers().size(), 1u);
  const AccelBoard& b = r.accelerometers()[0];
  EXPECT_EQ(b.name, "accel_imu");
  EXPECT_EQ(r.links()[b.link].name, "torso");
  EXPECT_TRUE(b.offset.translation().isApprox(Eigen::Vector3d(0.02, 0, 0)));
  // rpy = (0, -pi/2, 0): the board's x axis is the torso's z axis.
  EXPECT_TRUE(
      (b.offset.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(RosUrdf, MasslessLinkOnAMovingJointIsAnError) {
  const std::string e =
      ErrorOf("<robot name=\"r\">\n<link name=\"a\">" + Inertial() +
              "</link>\n"
              "<link name=\"wheel\"/>\n"
              "<joint name=\"spin\" type=\"revolute\"><parent link=\"a\"/>"
              "<child link=\"wheel\"/><limit lower=\"-1\" upper=\"1\"/></joint>\n</robot>");
  EXPECT_NE(e.find("ros.urdf:3: <link name=\"wheel\">: massless link (no <inertial>) on "
                   "revolute joint \"spin\""),
            std::string::npos)
      << e;
}

TEST(RosUrdf, MasslessRootNeedsExactlyOneFixedBody) {
  const std::string two =
      ErrorOf("<robot name=\"r\">\n<link name=\"base_link\"/>\n<link name=\"a\">" + Inertial() +
              "</link>\n<link name=\"b\">" + Inertial() +
              "</link>\n"
              "<joint name=\"ja\" type=\"fixed\"><parent link=\"base_link\"/>"
              "<child link=\"a\"/></joint>\n"
              "<joint name=\"jb\" type=\"fixed\"><parent link=\"base_link\"/>"
              "<child link=\"b\"/></joint>\n</robot>");
  EXPECT_NE(two.find("ros.urdf:2: <link name=\"base_link\">: massless root link"),
            std::string::npos)
      << two;
  EXPECT_NE(two.find("it holds 2"), std::string::npos) << two;
  const std::string moving =
      ErrorOf("<robot name=\"r\">\n<link name=\"base_link\"/>\n<link name=\"a\">" + Inertial() +
              "</link>\n<joint name=\"ja\" type=\"revolute\"><parent link=\"base_link\"/>"
              "<child link=\"a\"/><limit lower=\"-1\" upper=\"1\"/></joint>\n</robot>");
  EXPECT_NE(moving.find("massless root link"), std::string::npos) << moving;
  const std::string alone = ErrorOf("<robot name=\"r\">\n<link name=\"base_link\"/>\n</robot>");
  EXPECT_NE(alone.find("massless root link"), std::string::npos) << alone;
}

TEST(RosUrdf, MeshCollisionNamesTheLinkAndExplainsTheUri) {
  const std::string head = "<robot name=\"r\">\n<link name=\"foot\">" + Inertial() + "\n";
  std::string e = ErrorOf(head +
                          "<collision><geometry><mesh filename=\"package://bioloid_description/"
                          "meshes/foot.stl\"/></geometry></collision></link>\n</robot>");
  EXPECT_NE(e.find("ros.urdf:3: <mesh>: link \"foot\": unsupported geometry: mesh "
                   "\"package://bioloid_description/meshes/foot.stl\""),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("package:// names a file inside a ROS package"), std::string::npos) << e;
  e = ErrorOf(head +
              "<collision><geometry><mesh filename=\"file:///home/me/foot.stl\"/>"
              "</geometry></collision></link>\n</robot>");
  EXPECT_NE(e.find("file:// names a path on the machine that wrote the URDF"), std::string::npos)
      << e;
  // A mesh in <visual> is fine: visuals are skipped.
  auto ok = ParseRobotModel(head +
                                "<visual><geometry><mesh filename=\"package://x/y.dae\"/>"
                                "</geometry></visual></link>\n</robot>",
                            "ros.urdf");
  EXPECT_TRUE(ok.ok()) << ok.error().message;
}

TEST(RosUrdf, XacroMacrosAndMasslessWorldChildrenAreExplained) {
  std::string e = ErrorOf(
      "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n"
      "<xacro:property name=\"w\" value=\"1\"/>\n</robot>");
  EXPECT_NE(e.find("ros.urdf:2: <xacro:property"), std::string::npos) << e;
  EXPECT_NE(e.find("expand the file first"), std::string::npos) << e;
  e = ErrorOf(
      "<robot name=\"r\">\n<link name=\"world\"/>\n<link name=\"frame\"/>\n"
      "<joint name=\"j\" type=\"fixed\"><parent link=\"world\"/>"
      "<child link=\"frame\"/></joint>\n</robot>");
  EXPECT_NE(e.find("ros.urdf:3: <link name=\"frame\">: massless link fixed to the world"),
            std::string::npos)
      << e;
}

TEST(RosUrdf, ZeroMassPointsAtTheMasslessForm) {
  const std::string e =
      ErrorOf("<robot name=\"r\">\n<link name=\"a\">" + Inertial(0) + "</link>\n</robot>");
  EXPECT_NE(e.find("mass must be positive (leave out <inertial> for a massless frame"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace simloid::sim
