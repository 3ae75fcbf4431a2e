#pragma once
// Left/right pairing of servos for the symmetry assumptions (§4.2.2, §4.3.4). Pairs are found by
// name only ("l_X" with "r_X"), so any URDF that follows the naming works; in the simulator
// equal angles on a pair give mirror-image poses, which is what makes sharing parameters sound.
#include <span>
#include <string>
#include <vector>

namespace simloid {

// One trajectory function of a controller and the servos it drives.
struct JointFunction {
  // Gene-name prefix: the joint without side for a pair ("hip_pitch"), else the servo name.
  std::string name;
  // Servo driven by the function's own parameters: the left one of a pair, or the only one.
  int primary = -1;
  // Right servo of a pair, driven by the mirrored parameters; -1 when unpaired.
  int mirror = -1;
};

// Without symmetry: one function per servo, in servo order. With symmetry: one function per
// l_/r_ pair (placed where the first of the two appears in servo order) plus one per unpaired
// servo (e.g. the waist).
std::vector<JointFunction> GroupServos(std::span<const std::string> servo_names, bool symmetric);

}  // namespace simloid
