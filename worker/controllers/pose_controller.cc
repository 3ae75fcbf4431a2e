#include "worker/controllers/pose_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <vector>

namespace simloid {
namespace {

class PoseController : public Controller {
 public:
  explicit PoseController(std::vector<double> pose) : pose_(std::move(pose)) {}
  void Compute(const ControllerInputs&, std::span<double> targets) override {
    if (targets.size() != pose_.size()) std::abort();  // broken REQUIRES of Controller::Compute
    std::copy(pose_.begin(), pose_.end(), targets.begin());
  }

 private:
  std::vector<double> pose_;
};

}  // namespace

Result<std::unique_ptr<Controller>> CreatePoseController(const PoseParams& params,
                                                         std::span<const std::string> servo_names) {
  std::vector<double> pose(servo_names.size(), 0.0);
  // Sorted so that the first error reported does not depend on the map's hash order.
  std::map<std::string, double> angles(params.angles_rad().begin(), params.angles_rad().end());
  for (const auto& [name, angle] : angles) {
    auto it = std::find(servo_names.begin(), servo_names.end(), name);
    if (it == servo_names.end()) {
      std::string known;
      for (const std::string& s : servo_names) known += (known.empty() ? "" : " ") + s;
      return MakeError("controller.pose.angles_rad: unknown servo '" + name +
                       "' (the robot's servos: " + known + ")");
    }
    if (!std::isfinite(angle))
      return MakeError("controller.pose.angles_rad[" + name + "]: expected a finite angle");
    pose[it - servo_names.begin()] = angle;
  }
  return std::unique_ptr<Controller>(new PoseController(std::move(pose)));
}

}  // namespace simloid
