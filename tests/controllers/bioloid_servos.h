#pragma once
// The Bioloid's servo order (index i = AX-12 ID i + 1), written out so the layout tests do not
// depend on the URDF; one test checks that the URDF agrees.
#include <string>
#include <vector>

namespace simloid::testing {

inline const std::vector<std::string>& BioloidServos() {
  static const std::vector<std::string> names = {"r_shoulder_pitch",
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
  return names;
}

inline int ServoIndex(const std::string& name) {
  const auto& n = BioloidServos();
  for (size_t i = 0; i < n.size(); ++i)
    if (n[i] == name) return static_cast<int>(i);
  return -1;
}

}  // namespace simloid::testing
