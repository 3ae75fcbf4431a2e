#include "common/genome/servo_groups.h"

#include <map>

namespace simloid {
namespace {

// "l_knee" -> ("knee", true); "r_knee" -> ("knee", false); other names -> ("", ...).
std::string SideFreeName(const std::string& name, bool* left) {
  if (name.size() > 2 && (name[0] == 'l' || name[0] == 'r') && name[1] == '_') {
    *left = name[0] == 'l';
    return name.substr(2);
  }
  return "";
}

}  // namespace

std::vector<JointFunction> GroupServos(std::span<const std::string> servo_names, bool symmetric) {
  std::vector<JointFunction> functions;
  if (!symmetric) {
    for (size_t i = 0; i < servo_names.size(); ++i)
      functions.push_back({servo_names[i], static_cast<int>(i), -1});
    return functions;
  }

  // Index every side-prefixed servo so a pair is recognised only when both sides exist.
  std::map<std::string, int> left_of, right_of;
  for (size_t i = 0; i < servo_names.size(); ++i) {
    bool left = false;
    std::string joint = SideFreeName(servo_names[i], &left);
    if (joint.empty()) continue;
    (left ? left_of : right_of).emplace(joint, static_cast<int>(i));
  }

  std::map<std::string, bool> emitted;
  for (size_t i = 0; i < servo_names.size(); ++i) {
    bool left = false;
    std::string joint = SideFreeName(servo_names[i], &left);
    bool paired = !joint.empty() && left_of.count(joint) && right_of.count(joint);
    if (!paired) {
      functions.push_back({servo_names[i], static_cast<int>(i), -1});
      continue;
    }
    if (emitted[joint]) continue;
    emitted[joint] = true;
    functions.push_back({joint, left_of[joint], right_of[joint]});
  }
  return functions;
}

}  // namespace simloid
