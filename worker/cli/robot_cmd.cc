// evo-worker robot: what a robot model file contains, as the simulator will build it.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "common/json_io.h"
#include "common/setup_loader.h"
#include "worker/cli/commands.h"
#include "worker/robot/robot_model.h"

namespace simloid::cli {
namespace {

const char* ShapeName(sim::Shape::Type t) {
  switch (t) {
    case sim::Shape::Type::kBox: return "box";
    case sim::Shape::Type::kCylinder: return "cylinder";
    case sim::Shape::Type::kSphere: return "sphere";
  }
  return "?";
}

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

}  // namespace

int RunRobot(const RobotOptions& o) {
  // The default is the model the default setup simulates, found the way setups find it.
  const std::string path =
      ResolveModelPath(o.model.empty() ? DefaultSetup().robot().model() : o.model);
  auto loaded = sim::LoadRobotModel(path);
  if (!loaded) {
    std::fprintf(stderr, "error: %s\n", loaded.error().message.c_str());
    return 2;
  }
  const sim::RobotModel& m = **loaded;
  if (!o.json) {
    for (const auto& n : m.notes()) std::fprintf(stderr, "note: %s: %s\n", path.c_str(), n.c_str());
  }
  // Positions are those of the standing zero pose: the lowest point on z = 0.
  const auto poses = m.StandingZeroPose();
  const Eigen::Vector3d com = m.CenterOfMass(poses);
  const double shoulder = m.ShoulderHeight();

  Json bodies = Json::array(), geoms = Json::array(), servos = Json::array(),
       boards = Json::array();
  for (size_t l = 0; l < m.links().size(); ++l) {
    const sim::Link& link = m.links()[l];
    if (link.mass <= 0) continue;
    Json b = Json::object();
    b["name"] = link.name;
    b["mass_kg"] = link.mass;
    b["com_m"] = Vec(poses[l] * link.com);
    b["geoms"] = static_cast<int>(link.collisions.size());
    bodies.push_back(std::move(b));
    for (const sim::Shape& s : link.collisions) {
      Json g = Json::object();
      g["link"] = link.name;
      g["type"] = ShapeName(s.type);
      if (s.type == sim::Shape::Type::kBox) g["size_m"] = Vec(s.size);
      if (s.type != sim::Shape::Type::kBox) g["radius_m"] = s.radius;
      if (s.type == sim::Shape::Type::kCylinder) g["length_m"] = s.length;
      g["center_m"] = Vec(poses[l] * s.origin.translation());
      geoms.push_back(std::move(g));
    }
  }
  for (const sim::Servo& s : m.servos()) {
    const sim::Joint& j = m.joints()[s.joint];
    Json v = Json::object();
    v["name"] = s.name;
    v["axis"] = Vec(poses[j.child].linear() * s.axis);
    v["lower"] = s.lower;
    v["upper"] = s.upper;
    v["parent"] = m.links()[j.parent].name;
    v["child"] = m.links()[j.child].name;
    servos.push_back(std::move(v));
  }
  for (const sim::AccelBoard& b : m.accelerometers()) {
    Json v = Json::object();
    v["name"] = b.name;
    const Eigen::Isometry3d frame = poses[b.link] * b.offset;
    v["position_m"] = Vec(frame.translation());
    v["x_axis"] = Vec(frame.linear().col(0));
    v["y_axis"] = Vec(frame.linear().col(1));
    boards.push_back(std::move(v));
  }

  if (o.json) {
    Json v = Json::object();
    v["model"] = path;
    v["bodies"] = std::move(bodies);
    v["geoms"] = std::move(geoms);
    v["servos"] = std::move(servos);
    v["accelerometers"] = std::move(boards);
    v["mass_kg"] = m.total_mass();
    v["shoulder_height_m"] = shoulder;  // null when the model has no shoulders
    v["com_m"] = Vec(com);
    Json notes = Json::array();
    for (const auto& n : m.notes()) notes.push_back(n);
    v["notes"] = std::move(notes);
    std::cout << DumpJson(v) << "\n";
    return 0;
  }

  std::printf("model  %s (%s)\n", path.c_str(), m.name().c_str());
  std::printf("\nbodies (%zu links with mass)\n", bodies.size());
  for (const auto& b : bodies) {
    std::printf("  %-22s %8.4f kg  %d geoms\n", b.at("name").get<std::string>().c_str(),
                b.at("mass_kg").get<double>(), b.at("geoms").get<int>());
  }
  std::printf("\ngeoms  %zu (", geoms.size());
  int boxes = 0, cylinders = 0, spheres = 0;
  for (const auto& g : geoms) {
    const std::string& t = g.at("type").get_ref<const std::string&>();
    boxes += t == "box";
    cylinders += t == "cylinder";
    spheres += t == "sphere";
  }
  std::printf("%d boxes, %d cylinders, %d spheres)\n", boxes, cylinders, spheres);
  std::printf("\nservos (%d, index = AX-12 id - 1 for the Bioloid)\n", m.num_servos());
  int index = 0;
  for (const sim::Servo& s : m.servos()) {
    const Eigen::Vector3d a = poses[m.joints()[s.joint].child].linear() * s.axis;
    std::printf("  %2d %-18s axis (%5.2f %5.2f %5.2f)  [%+.3f, %+.3f] rad\n", index++,
                s.name.c_str(), a.x(), a.y(), a.z(), s.lower, s.upper);
  }
  std::printf("\naccelerometers (%zu boards, 2 axes each)\n", m.accelerometers().size());
  for (const sim::AccelBoard& b : m.accelerometers()) {
    const Eigen::Vector3d p = (poses[b.link] * b.offset).translation();
    std::printf("  %-18s at (%.4f %.4f %.4f) m\n", b.name.c_str(), p.x(), p.y(), p.z());
  }
  std::printf("\nmass             %.4f kg\n", m.total_mass());
  if (std::isnan(shoulder)) {
    std::printf("shoulder height  n/a (no l_/r_shoulder_pitch joints)\n");
  } else {
    std::printf("shoulder height  %.4f m\n", shoulder);
  }
  std::printf("centre of mass   (%.4f %.4f %.4f) m, zero pose standing\n", com.x(), com.y(),
              com.z());
  return 0;
}

}  // namespace simloid::cli
