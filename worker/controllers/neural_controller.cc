#include "worker/controllers/neural_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "common/genome/servo_groups.h"

namespace simloid {
namespace {

constexpr double kInitialActivation1 = 0.01;  // figure 4.8
// Times are multiples of the update period only up to rounding; an update due at n/hz must not
// slip to the next call because n/hz * hz came out as n - 1e-15.
constexpr double kUpdateTimeSlack = 1e-9;

class NeuralController : public Controller {
 public:
  NeuralController(const NeuralParams& params, std::vector<JointFunction> functions,
                   std::span<const double> genome, size_t num_servos)
      : params_(params),
        functions_(std::move(functions)),
        w_{genome[0], genome[1], genome[2], genome[3]},
        outputs_(genome.begin() + 4, genome.end()),
        num_servos_(num_servos) {}

  double update_period_seconds() const override { return 1.0 / params_.update_hz(); }

  void Compute(const ControllerInputs& inputs, std::span<double> targets) override {
    if (targets.size() != num_servos_) std::abort();  // broken REQUIRES of Controller::Compute

    // A touch-down is remembered until the next net update consumes it. Feet already down at
    // the first call (the robot stands at the start) are no touch-down.
    const bool left = inputs.left_foot_contact, right = inputs.right_foot_contact;
    if (contacts_seen_ && ((left && !left_contact_) || (right && !right_contact_)))
      impulse_pending_ = true;
    contacts_seen_ = true;
    left_contact_ = left;
    right_contact_ = right;

    const auto due =
        static_cast<uint64_t>(std::floor(inputs.time * params_.update_hz() + kUpdateTimeSlack));
    while (updates_ < due) Update();

    const double o1 = std::tanh(a1_), o2 = std::tanh(a2_);
    std::fill(targets.begin(), targets.end(), 0.0);
    for (size_t f = 0; f < functions_.size(); ++f) {
      const double w1 = outputs_[3 * f], w2 = outputs_[3 * f + 1], theta = outputs_[3 * f + 2];
      targets[functions_[f].primary] = params_.output_scale_rad() * (w1 * o1 + w2 * o2 + theta);
      if (functions_[f].mirror >= 0) {
        targets[functions_[f].mirror] =
            params_.output_scale_rad() * ((-w1) * o1 + (-w2) * o2 + theta);
      }
    }
  }

 private:
  void Update() {
    double input = 0;
    switch (params_.coupling()) {
      case NeuralParams::HARMONIC:
        input = std::sin(2 * std::numbers::pi * params_.coupling_periods_per_update() *
                         static_cast<double>(updates_));
        break;
      case NeuralParams::FOOT_CONTACT:
        input = impulse_pending_ ? 1.0 : 0.0;
        impulse_pending_ = false;
        break;
      default: break;
    }
    const double t1 = std::tanh(a1_), t2 = std::tanh(a2_);
    const double next1 = w_[0] * t1 + w_[1] * t2 + params_.coupling_weight() * input;
    const double next2 = w_[2] * t1 + w_[3] * t2;
    a1_ = next1;
    a2_ = next2;
    ++updates_;
  }

  NeuralParams params_;
  std::vector<JointFunction> functions_;
  double w_[4];                  // w11, w12, w21, w22
  std::vector<double> outputs_;  // per function: w1, w2, theta
  size_t num_servos_;
  double a1_ = kInitialActivation1, a2_ = 0;
  uint64_t updates_ = 0;
  bool contacts_seen_ = false, left_contact_ = false, right_contact_ = false;
  bool impulse_pending_ = false;
};

}  // namespace

Result<std::unique_ptr<Controller>> CreateNeuralController(const NeuralParams& params,
                                                           std::span<const std::string> servo_names,
                                                           std::span<const double> genome) {
  if (!(params.update_hz() > 0))
    return MakeError("controller.neural.update_hz: expected > 0, got " +
                     std::to_string(params.update_hz()));
  const size_t expected = DescribeNeuralGenome(params, servo_names).size();
  if (genome.size() != expected) {
    return MakeError(std::string("neural_oscillator controller (") +
                     (params.symmetric() ? "symmetric, " : "") +
                     std::to_string(servo_names.size()) + " servos): expected " +
                     std::to_string(expected) + " genes, got " + std::to_string(genome.size()));
  }
  for (size_t i = 0; i < genome.size(); ++i) {
    if (!std::isfinite(genome[i]))
      return MakeError("neural_oscillator controller: gene " + std::to_string(i) +
                       " is not finite");
  }
  return std::unique_ptr<Controller>(new NeuralController(
      params, GroupServos(servo_names, params.symmetric()), genome, servo_names.size()));
}

}  // namespace simloid
