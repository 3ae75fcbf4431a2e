// The master's URDF reader (common/genome/servo_names.h) against the worker's full parser: a
// servo order that differed would put every gene on the wrong joint.
#include "common/genome/servo_names.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "common/setup_files.h"
#include "worker/robot/robot_model.h"

namespace simloid {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> FullParserServos(const Result<std::shared_ptr<const sim::RobotModel>>& m) {
  std::vector<std::string> names;
  for (const sim::Servo& s : (*m)->servos()) names.push_back(s.name);
  return names;
}

// Every URDF in the tree outside the build: the shipped models and every test's data, so a new
// file is held to the same order without being named here.
std::vector<std::string> UrdfsInTree() {
  std::vector<std::string> paths;
  for (const char* dir : {"worker", "tests"}) {
    for (const auto& e : fs::recursive_directory_iterator(fs::path(SIMLOID_SOURCE_DIR) / dir))
      if (e.is_regular_file() && e.path().extension() == ".urdf") paths.push_back(e.path());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

TEST(ServoNames, FullParserOrderOnEveryUrdfInTheTree) {
  const std::vector<std::string> paths = UrdfsInTree();
  // bioloid.urdf, ros_style_robot.urdf, small_robot.urdf and servo_rig.urdf at least.
  ASSERT_GE(paths.size(), 4u);
  // The contact tests' rigs (a lone box, a lone foot) have no servo; the rest must have some,
  // so the comparison is not of empty lists.
  size_t with_servos = 0;
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    auto full = sim::LoadRobotModel(path);
    ASSERT_TRUE(full.ok()) << full.error().message;
    auto names = LoadServoNames(path);
    ASSERT_TRUE(names.ok()) << names.error().message;
    EXPECT_EQ(*names, FullParserServos(full));
    if (!names->empty()) ++with_servos;
  }
  EXPECT_GE(with_servos, 4u);
}

TEST(ServoNames, BioloidHasNineteenServosInAx12IdOrder) {
  auto names = LoadServoNames(std::string(SIMLOID_SOURCE_DIR) + "/worker/models/bioloid.urdf");
  ASSERT_TRUE(names.ok()) << names.error().message;
  ASSERT_EQ(names->size(), 19u);
  EXPECT_EQ(names->front(), "r_shoulder_pitch");
  EXPECT_EQ(names->back(), "waist");
}

// Joints before links, fixed joints between revolute ones and a massless frame the full parser
// merges: none of it moves a servo.
TEST(ServoNames, FullParserOrderWithFixedJointsAndMasslessFrames) {
  const std::string urdf = R"(<robot name="mixed">
  <joint name="z_first" type="revolute"><parent link="base"/><child link="a"/>
    <limit lower="-1" upper="1"/></joint>
  <joint name="frame_fix" type="fixed"><parent link="a"/><child link="frame"/></joint>
  <joint name="m_second" type="revolute"><parent link="frame"/><child link="b"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1"/></joint>
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="a"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="frame"/>
  <link name="b"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="a_third" type="revolute"><parent link="b"/><child link="c"/>
    <limit lower="-1" upper="1"/></joint>
  <link name="c"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>)";
  auto full = sim::ParseRobotModel(urdf, "mixed.urdf");
  ASSERT_TRUE(full.ok()) << full.error().message;
  auto names = ParseServoNames(urdf, "mixed.urdf");
  ASSERT_TRUE(names.ok()) << names.error().message;
  EXPECT_EQ(*names, FullParserServos(full));
  EXPECT_EQ(*names, (std::vector<std::string>{"z_first", "m_second", "a_third"}));
}

void ExpectError(const Result<std::vector<std::string>>& r, const std::string& part) {
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
}

TEST(ServoNames, ErrorsNameTheFileTheLineAndWhatWasExpected) {
  ExpectError(LoadServoNames("/nonexistent/robot.urdf"),
              "/nonexistent/robot.urdf: cannot open robot model (URDF) file");
  ExpectError(ParseServoNames("<robot><joint", "x.urdf"), "x.urdf:1: not well-formed XML");
  ExpectError(ParseServoNames("<model/>", "x.urdf"),
              "x.urdf:1: <model>: the root element must be <robot>");
  ExpectError(ParseServoNames("<robot>\n<joint type=\"fixed\"/></robot>", "x.urdf"),
              "x.urdf:2: <joint>: joint without a name");
  ExpectError(ParseServoNames("<robot>\n\n<joint name=\"j\"/></robot>", "x.urdf"),
              "x.urdf:3: <joint name=\"j\">: joint without type");
  ExpectError(ParseServoNames("<robot><joint name=\"j\" type=\"continuous\"/></robot>", "x.urdf"),
              "x.urdf:1: <joint name=\"j\">: unsupported joint type \"continuous\" (only "
              "revolute and fixed)");
  ExpectError(ParseServoNames("<robot><joint name=\"j\" type=\"revolute\"/>\n"
                              "<joint name=\"j\" type=\"revolute\"/></robot>",
                              "x.urdf"),
              "x.urdf:2: <joint name=\"j\">: duplicate joint name");
  ExpectError(ServoNamesForModel(""), "robot.model: expected the path of a URDF file");
}

// A setup from a master names its model by content; the errors then name the field.
TEST(ServoNames, ModelByContentHash) {
  const std::string urdf = "<robot><joint name=\"only\" type=\"revolute\"/></robot>";
  const std::string hash = Sha256Hex(urdf);
  ASSERT_TRUE(PutSetupFile(hash, urdf).ok());
  auto names = ServoNamesForModel(FileRef(hash));
  ASSERT_TRUE(names.ok()) << names.error().message;
  EXPECT_EQ(*names, std::vector<std::string>{"only"});

  const std::string bad = "<robot><joint name=\"j\" type=\"planar\"/></robot>";
  const std::string bad_hash = Sha256Hex(bad);
  ASSERT_TRUE(PutSetupFile(bad_hash, bad).ok());
  ExpectError(ServoNamesForModel(FileRef(bad_hash)), "robot.model sha256:");
}

}  // namespace
}  // namespace simloid
