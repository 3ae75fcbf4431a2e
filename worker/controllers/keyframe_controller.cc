#include "worker/controllers/keyframe_controller.h"

#include "common/setup_files.h"

namespace simloid {
namespace {

class KeyframeController : public Controller {
 public:
  explicit KeyframeController(KeyframePlayer player) : player_(std::move(player)) {}
  void Compute(const ControllerInputs& inputs, std::span<double> targets) override {
    player_.Sample(inputs.time, targets);
  }

 private:
  KeyframePlayer player_;
};

}  // namespace

Result<std::unique_ptr<Controller>> CreateKeyframeController(
    const KeyframeMotion& motion, std::span<const std::string> servo_names) {
  auto player = KeyframePlayer::Create(motion, servo_names);
  if (!player.ok()) return player.error();
  return std::unique_ptr<Controller>(new KeyframeController(std::move(player).value()));
}

Result<std::unique_ptr<Controller>> CreateKeyframeController(
    const KeyframeParams& params, std::span<const std::string> servo_names) {
  if (params.file().empty())
    return MakeError("controller.keyframe.file: expected the path of a keyframe file");
  Result<KeyframeMotion> motion = MakeError("");
  if (IsFileRef(params.file())) {
    auto text = ReadSetupFile(params.file(), "controller.keyframe.file");
    if (!text.ok()) return text.error();
    motion = ParseKeyframes(*text, "controller.keyframe.file " + params.file().substr(0, 19));
  } else {
    motion = ReadKeyframeFile(params.file());
  }
  if (!motion.ok()) return motion.error();
  return CreateKeyframeController(*motion, servo_names);
}

}  // namespace simloid
