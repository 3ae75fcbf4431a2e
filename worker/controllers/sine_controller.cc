#include "worker/controllers/sine_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "common/genome/servo_groups.h"
#include "common/genome/sine_layout.h"

namespace simloid {
namespace {

constexpr double kPi = std::numbers::pi;

class SineController : public Controller {
 public:
  struct Steering {
    JointFunction function;
    double c, a, b;  // genes "steer.<function>.c/.a/.b"
  };

  SineController(std::vector<JointFunction> functions, int harmonics, bool half_period_mirror,
                 double ramp_seconds, double start_phase, double frequency_hz,
                 std::span<const double> coefficients, std::vector<Steering> steering,
                 size_t num_servos)
      : functions_(std::move(functions)),
        harmonics_(harmonics),
        half_period_mirror_(half_period_mirror),
        ramp_seconds_(ramp_seconds),
        start_phase_(start_phase),
        frequency_hz_(frequency_hz),
        coefficients_(coefficients.begin(), coefficients.end()),
        steering_(std::move(steering)),
        num_servos_(num_servos) {}

  bool reads_heading() const override { return !steering_.empty(); }

  void Compute(const ControllerInputs& inputs, std::span<double> targets) override {
    if (targets.size() != num_servos_) std::abort();  // broken REQUIRES of Controller::Compute
    // Unshifted, the phase is computed as it always was, so every stored gait keeps its bits.
    const double tp = start_phase_ == 0 ? inputs.time * frequency_hz_ * 2 * kPi
                                        : (inputs.time * frequency_hz_ + start_phase_) * 2 * kPi;
    const size_t stride = 1 + 2 * harmonics_;
    double ramp = 1.0;
    if (ramp_seconds_ > 0 && inputs.time < ramp_seconds_) {
      const double x = std::max(0.0, inputs.time / ramp_seconds_);
      ramp = x * x * (3 - 2 * x);  // smoothstep: no jerk where the ramp begins or ends
    }
    std::fill(targets.begin(), targets.end(), 0.0);
    for (size_t f = 0; f < functions_.size(); ++f) {
      const double* c = &coefficients_[f * stride];
      targets[functions_[f].primary] = Ramped(c, tp, false, ramp);
      if (functions_[f].mirror >= 0) targets[functions_[f].mirror] = Ramped(c, tp, true, ramp);
    }
    if (!steering_.empty()) Steer(inputs.heading_rad, tp, targets);
  }

 private:
  // At full amplitude the series is summed as it always was, so gaits without a ramp (and any
  // gait once its ramp is over) keep their bits.
  double Ramped(const double* c, double tp, bool mirror, double ramp) const {
    if (ramp == 1.0) return Series(c, tp, mirror);
    return c[0] + ramp * (Series(c, tp, mirror) - c[0]);
  }

  // Terms with a zero amplitude are skipped, not added as 0 * sin(...): a lifted genome's new
  // terms then change no bit of the result (adding +0.0 would turn a -0.0 into +0.0).
  // The mirror's phase offset is pi for every harmonic (eq. 4.6), or n * pi reduced to pi for
  // odd n and nothing for even n (half a period later), so even harmonics keep their bits.
  double Series(const double* c, double tp, bool mirror) const {
    double value = c[0];
    for (int n = 1; n <= harmonics_; ++n) {
      const double amplitude = c[2 * n - 1];
      if (amplitude == 0.0) continue;
      if (mirror && (!half_period_mirror_ || n % 2 == 1))
        value += amplitude * std::sin(n * tp + (c[2 * n] + kPi));
      else
        value += amplitude * std::sin(n * tp + c[2 * n]);
    }
    return value;
  }

  // Past a 0.5 rad (29 degree) error the correction stops growing: a robot that has turned
  // that far is off its line anyway, and a larger error would only drive joints to their stops.
  void Steer(double heading_rad, double tp, std::span<double> targets) const {
    const double e = std::clamp(heading_rad, -0.5, 0.5);
    const double s = std::sin(tp), k = std::cos(tp);
    for (const Steering& st : steering_) {
      if (st.c == 0 && st.a == 0 && st.b == 0) continue;  // an unevolved term keeps every bit
      targets[st.function.primary] += e * (st.c + st.a * s + st.b * k);
      // The mirror image (equal angles are mirror-image poses), half a period later: the same
      // heading error turns both legs the same way.
      if (st.function.mirror >= 0) targets[st.function.mirror] += e * (-st.c + st.a * s + st.b * k);
    }
  }

  std::vector<JointFunction> functions_;
  int harmonics_;
  bool half_period_mirror_;
  double ramp_seconds_;
  double start_phase_;  // cycles
  double frequency_hz_;
  std::vector<double> coefficients_;  // per function: a0, a1, b1, ..., aN, bN
  std::vector<Steering> steering_;
  size_t num_servos_;
};

}  // namespace

double SineFrequencyHz(const SineParams& params, double gene) {
  const double g = std::clamp(gene, -kPi, kPi);
  const double fraction = (g + kPi) / (2 * kPi);
  return params.min_frequency_hz() *
         std::pow(params.max_frequency_hz() / params.min_frequency_hz(), fraction);
}

Result<std::unique_ptr<Controller>> CreateSineController(const SineParams& params,
                                                         std::span<const std::string> servo_names,
                                                         std::span<const double> genome) {
  if (!(params.min_frequency_hz() > 0) ||
      !(params.min_frequency_hz() < params.max_frequency_hz())) {
    return MakeError("controller.sine: expected 0 < min_frequency_hz < max_frequency_hz, got " +
                     std::to_string(params.min_frequency_hz()) + " and " +
                     std::to_string(params.max_frequency_hz()));
  }
  std::vector<JointFunction> functions = GroupServos(servo_names, params.symmetric());
  auto steered = SteeredSineFunctions(params, functions);
  if (!steered) return steered.error();
  const size_t expected = DescribeSineGenome(params, servo_names).size();
  if (genome.size() != expected) {
    return MakeError("sine controller (harmonics " + std::to_string(params.harmonics()) +
                     (params.symmetric() ? ", symmetric" : "") + ", " +
                     std::to_string(servo_names.size()) + " servos): expected " +
                     std::to_string(expected) + " genes, got " + std::to_string(genome.size()));
  }
  for (size_t i = 0; i < genome.size(); ++i) {
    if (!std::isfinite(genome[i]))
      return MakeError("sine controller: gene " + std::to_string(i) + " is not finite");
  }
  const size_t pattern = 1 + functions.size() * (1 + 2 * params.harmonics());
  std::vector<SineController::Steering> steering;
  for (size_t i = 0; i < steered->size(); ++i) {
    const double* g = &genome[pattern + 3 * i];
    steering.push_back({(*steered)[i], g[0], g[1], g[2]});
  }
  return std::unique_ptr<Controller>(
      new SineController(std::move(functions), static_cast<int>(params.harmonics()),
                         params.symmetric() && params.half_period_mirror(), params.ramp_seconds(),
                         params.start_phase(), SineFrequencyHz(params, genome[0]),
                         genome.subspan(1, pattern - 1), std::move(steering), servo_names.size()));
}

}  // namespace simloid
