#include "common/genome/servo_names.h"

#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include <tinyxml2.h>

#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "common/xml_error.h"

namespace simloid {
namespace {

using tinyxml2::XMLElement;

// The full parser's error form, so a URDF refused here reads as it would on a worker.
Error ErrorAt(const std::string& origin, const XMLElement* e, const std::string& what) {
  return XmlErrorAt(origin, e, what);
}

}  // namespace

Result<std::vector<std::string>> ParseServoNames(const std::string& urdf_text,
                                                 const std::string& origin) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(urdf_text.data(), urdf_text.size()) != tinyxml2::XML_SUCCESS) {
    return MakeError(origin + ":" + std::to_string(doc.ErrorLineNum()) +
                     ": not well-formed XML: " + doc.ErrorStr());
  }
  const XMLElement* robot = doc.RootElement();
  if (!robot || std::string_view(robot->Name()) != "robot")
    return ErrorAt(origin, robot, "the root element must be <robot>");

  std::vector<std::string> servos;
  std::set<std::string, std::less<>> joint_names;
  for (const XMLElement* e = robot->FirstChildElement("joint"); e;
       e = e->NextSiblingElement("joint")) {
    const char* name = e->Attribute("name");
    if (!name || !*name) return ErrorAt(origin, e, "joint without a name");
    if (!joint_names.insert(name).second) return ErrorAt(origin, e, "duplicate joint name");
    const char* type = e->Attribute("type");
    if (!type) return ErrorAt(origin, e, "joint without type");
    const std::string_view t = type;
    if (t == "revolute") {
      servos.emplace_back(name);
    } else if (t != "fixed") {
      // Skipping it would shift every later servo's genes against the worker's order.
      return ErrorAt(
          origin, e,
          std::string("unsupported joint type \"") + type + "\" (only revolute and fixed)");
    }
  }
  return servos;
}

Result<std::vector<std::string>> LoadServoNames(const std::string& urdf_path) {
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) return MakeError(urdf_path + ": cannot open robot model (URDF) file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseServoNames(text.str(), urdf_path);
}

Result<std::vector<std::string>> ServoNamesForModel(const std::string& model) {
  if (model.empty()) return MakeError("robot.model: expected the path of a URDF file");
  if (!IsFileRef(model)) return LoadServoNames(ResolveModelPath(model));
  auto text = ReadSetupFile(model, "robot.model");
  if (!text) return text.error();
  // Messages name the field and a hash prefix: the file's path was on the master's machine.
  return ParseServoNames(*text, "robot.model " + model.substr(0, 19));
}

}  // namespace simloid
