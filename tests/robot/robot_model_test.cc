// The URDF loader and the shipped Bioloid model (issue 2, "The world" and "Done means").
#include "worker/robot/robot_model.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace simloid::sim {
namespace {

const std::string kBioloid = std::string(SIMLOID_SOURCE_DIR) + "/worker/models/bioloid.urdf";
const std::string kData = std::string(SIMLOID_SOURCE_DIR) + "/tests/sim/data/";

std::shared_ptr<const RobotModel> Bioloid() {
  auto m = LoadRobotModel(kBioloid);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
  return m.ok() ? *m : nullptr;
}

TEST(BioloidModel, CountsMatchTheThesis) {
  auto m = Bioloid();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->num_links_with_mass(), 28);
  EXPECT_EQ(static_cast<int>(m->links().size()), 28);
  int boxes = 0;
  for (const auto& l : m->links())
    for (const auto& s : l.collisions) boxes += s.type == Shape::Type::kBox ? 1 : 0;
  EXPECT_EQ(boxes, 57);
  EXPECT_EQ(m->num_collision_shapes(), 57);
  EXPECT_EQ(m->accelerometers().size(), 8u);
}

TEST(BioloidModel, ServosInAx12IdOrder) {
  auto m = Bioloid();
  ASSERT_TRUE(m);
  const std::vector<std::string> expected = {"r_shoulder_pitch",
                                             "l_shoulder_pitch",
                                             "r_shoulder_roll",
                                             "l_shoulder_roll",
                                             "r_elbow",
                                             "l_elbow",
                                             "r_hip_yaw",
                                             "l_hip_yaw",
                                             "r_hip_roll",
                                             "l_hip_roll",
                                             "r_hip_pitch",
                                             "l_hip_pitch",
                                             "r_knee",
                                             "l_knee",
                                             "r_ankle_pitch",
                                             "l_ankle_pitch",
                                             "r_ankle_roll",
                                             "l_ankle_roll",
                                             "waist"};
  ASSERT_EQ(m->num_servos(), 19);
  for (int i = 0; i < 19; ++i) {
    EXPECT_EQ(m->servos()[i].name, expected[i]) << "servo " << i;
    EXPECT_LT(m->servos()[i].lower, m->servos()[i].upper) << expected[i];
  }
  EXPECT_GE(m->FindLink("l_foot"), 0);
  EXPECT_GE(m->FindLink("r_foot"), 0);
  EXPECT_EQ(m->links()[m->root_link()].name, "pelvis");
}

TEST(BioloidModel, MassAndShoulderHeight) {
  auto m = Bioloid();
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->total_mass(), 2.3, 0.03 * 2.3);
  EXPECT_NEAR(m->ShoulderHeight(), 0.34, 0.01);
  const auto poses = m->StandingZeroPose();
  EXPECT_NEAR(m->LowestPoint(poses), 0.0, 1e-12);
  // The centre of mass must lie over the feet, or the zero pose cannot stand.
  const Eigen::Vector3d com = m->CenterOfMass(poses);
  EXPECT_LT(std::abs(com.x()), 0.0505);
  EXPECT_NEAR(com.y(), 0.0, 1e-9);
}

TEST(BioloidModel, SolesAre61By101By9Millimetres) {
  auto m = Bioloid();
  ASSERT_TRUE(m);
  for (const char* foot : {"l_foot", "r_foot"}) {
    const auto& shapes = m->links()[m->FindLink(foot)].collisions;
    bool found = false;
    for (const auto& s : shapes) {
      found = found || (s.size - Eigen::Vector3d(0.101, 0.061, 0.009)).norm() < 1e-12;
    }
    EXPECT_TRUE(found) << foot;
  }
}

// §4.2.2's symmetric controllers assume equal angles give mirror images (y -> -y).
TEST(BioloidModel, EqualAnglesGiveMirrorImagePoses) {
  auto m = Bioloid();
  ASSERT_TRUE(m);
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> q(m->num_servos(), 0.0);
    for (int i = 0; i < m->num_servos(); ++i) {
      const auto& s = m->servos()[i];
      if (s.name[0] != 'l') continue;
      std::uniform_real_distribution<double> u(s.lower, s.upper);
      q[i] = u(rng);
      const int r = m->FindServo("r" + s.name.substr(1));
      ASSERT_GE(r, 0) << s.name;
      q[r] = q[i];
    }
    const auto poses = m->LinkPoses(q);
    const Eigen::Matrix3d mirror = Eigen::Vector3d(1, -1, 1).asDiagonal();
    int pairs = 0;
    for (size_t l = 0; l < m->links().size(); ++l) {
      const std::string& name = m->links()[l].name;
      std::string partner;
      if (name.rfind("l_", 0) == 0) partner = "r_" + name.substr(2);
      if (name.rfind("accel_l_", 0) == 0) partner = "accel_r_" + name.substr(8);
      if (partner.empty()) continue;
      const int r = m->FindLink(partner);
      ASSERT_GE(r, 0) << name;
      ++pairs;
      const Eigen::Vector3d pl = poses[l].translation();
      const Eigen::Vector3d pr = poses[r].translation();
      EXPECT_LT((pl - mirror * pr).norm(), 1e-9) << name << " trial " << trial;
      // Orientation: the mirror image of a rotation R is M R M.
      EXPECT_LT((poses[l].linear() - mirror * poses[r].linear() * mirror).norm(), 1e-9) << name;
      // And the centres of mass (inertial origins) mirror too.
      const Eigen::Vector3d cl = poses[l] * m->links()[l].com;
      const Eigen::Vector3d cr = poses[r] * m->links()[r].com;
      EXPECT_LT((cl - mirror * cr).norm(), 1e-9) << name;
    }
    EXPECT_EQ(pairs, 12);  // 9 limb links and 3 boards per side
  }
}

TEST(BioloidModel, KneeFlexionIsPositiveOnBothSides) {
  auto m = Bioloid();
  ASSERT_TRUE(m);
  std::vector<double> q(m->num_servos(), 0.0);
  q[m->FindServo("l_knee")] = 0.5;
  q[m->FindServo("r_knee")] = 0.5;
  const auto zero = m->StandingZeroPose();
  const auto bent = m->LinkPoses(q, zero[m->root_link()]);
  for (const char* foot : {"l_foot", "r_foot"}) {
    const int f = m->FindLink(foot);
    // The foot swings backwards (-x) and up, as a human knee bends.
    EXPECT_LT(bent[f].translation().x(), zero[f].translation().x() - 0.01) << foot;
    EXPECT_GT(bent[f].translation().z(), zero[f].translation().z()) << foot;
  }
}

TEST(SmallModel, CylindersSpheresAndFixedJointsLoad) {
  auto m = LoadRobotModel(kData + "small_robot.urdf");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ((*m)->num_servos(), 2);
  EXPECT_EQ((*m)->links().size(), 5u);
  EXPECT_NEAR((*m)->total_mass(), 0.85, 1e-12);
  EXPECT_TRUE(std::isnan((*m)->ShoulderHeight()));
  EXPECT_NEAR((*m)->LowestPoint((*m)->StandingZeroPose()), 0.0, 1e-12);
}

// --- errors name the file, the element and its line ---------------------------------------

std::string ErrorOf(const std::string& urdf) {
  auto m = ParseRobotModel(urdf, "bad.urdf");
  return m.ok() ? std::string("(loaded)") : m.error().message;
}

constexpr const char* kOkLink =
    "<link name=\"a\"><inertial><mass value=\"1\"/>"
    "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\"/></inertial></link>\n";

TEST(UrdfErrors, MissingFile) {
  auto m = LoadRobotModel("/nonexistent/robot.urdf");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("/nonexistent/robot.urdf"), std::string::npos);
}

TEST(UrdfErrors, JointWithoutParent) {
  const std::string e =
      ErrorOf(std::string("<robot name=\"r\">\n") + kOkLink +
              "<link name=\"b\"><inertial><mass value=\"1\"/>"
              "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\"/></inertial></link>\n"
              "<joint name=\"j\" type=\"fixed\"><child link=\"b\"/></joint>\n"
              "</robot>");
  EXPECT_NE(e.find("bad.urdf:4: <joint name=\"j\">"), std::string::npos) << e;
  EXPECT_NE(e.find("<parent>"), std::string::npos) << e;
}

TEST(UrdfErrors, LinkWithoutInertia) {
  const std::string e = ErrorOf("<robot name=\"r\">\n\n<link name=\"a\"/>\n</robot>");
  EXPECT_NE(e.find("bad.urdf:3: <link name=\"a\">"), std::string::npos) << e;
  EXPECT_NE(e.find("inertial"), std::string::npos) << e;
}

TEST(UrdfErrors, MeshGeometry) {
  const std::string e = ErrorOf(
      "<robot name=\"r\">\n<link name=\"a\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\"/></inertial>\n"
      "<collision><geometry>\n<mesh filename=\"a.stl\"/></geometry></collision></link>\n</robot>");
  EXPECT_NE(e.find("bad.urdf:4: <mesh>"), std::string::npos) << e;
  EXPECT_NE(e.find("unsupported geometry"), std::string::npos) << e;
}

TEST(UrdfErrors, UnsupportedElementAndJointType) {
  // ROS's extra elements are skipped (ros_urdf_test), anything else is still a mistake.
  std::string e = ErrorOf(std::string("<robot name=\"r\">\n") + kOkLink + "<lnk/>\n</robot>");
  EXPECT_NE(e.find("bad.urdf:3: <lnk>: unsupported element"), std::string::npos) << e;
  e = ErrorOf(std::string("<robot name=\"r\">\n") + kOkLink +
              "<link name=\"b\"><inertial><mass value=\"1\"/>"
              "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\"/></inertial></link>\n"
              "<joint name=\"s\" type=\"prismatic\"><parent link=\"a\"/><child link=\"b\"/></joint>"
              "\n</robot>");
  EXPECT_NE(e.find("bad.urdf:4: <joint name=\"s\">"), std::string::npos) << e;
  EXPECT_NE(e.find("prismatic"), std::string::npos) << e;
}

TEST(UrdfErrors, UnknownLinkCycleAndTwoRoots) {
  std::string e = ErrorOf(std::string("<robot name=\"r\">\n") + kOkLink +
                          "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/>"
                          "<child link=\"ghost\"/></joint>\n</robot>");
  EXPECT_NE(e.find("unknown link \"ghost\""), std::string::npos) << e;
  EXPECT_NE(e.find("bad.urdf:3: <child>"), std::string::npos) << e;

  const std::string b =
      "<link name=\"b\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\"/></inertial></link>\n";
  e = ErrorOf(std::string("<robot name=\"r\">\n") + kOkLink + b + "</robot>");
  EXPECT_NE(e.find("<link name=\"b\">: second root"), std::string::npos) << e;

  const std::string c =
      "<link name=\"c\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\"/></inertial></link>\n";
  e = ErrorOf(std::string("<robot name=\"r\">\n") + kOkLink + b + c +
              "<joint name=\"j1\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"
              "<joint name=\"j2\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>\n"
              "</robot>");
  EXPECT_NE(e.find("cycle"), std::string::npos) << e;
}

TEST(UrdfErrors, RevoluteNeedsLimitsAndPhysicalInertia) {
  const std::string b =
      "<link name=\"b\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\"/></inertial></link>\n";
  std::string e = ErrorOf(std::string("<robot name=\"r\">\n") + kOkLink + b +
                          "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/>"
                          "<child link=\"b\"/></joint>\n</robot>");
  EXPECT_NE(e.find("<joint name=\"j\">: revolute joint without <limit>"), std::string::npos) << e;
  e = ErrorOf(
      "<robot name=\"r\">\n<link name=\"a\"><inertial><mass value=\"1\"/>\n"
      "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"5e-3\"/></inertial></link>\n</robot>");
  EXPECT_NE(e.find("bad.urdf:3: <inertia>"), std::string::npos) << e;
}

}  // namespace
}  // namespace simloid::sim
