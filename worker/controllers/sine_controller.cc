#include "worker/controllers/sine_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "worker/controllers/servo_groups.h"

namespace simloid {
namespace {

constexpr double kPi = std::numbers::pi;

class SineController : public Controller {
 public:
  SineController(std::vector<JointFunction> functions, int harmonics, bool half_period_mirror,
                 double ramp_seconds, double start_phase, double frequency_hz,
                 std::span<const double> coefficients, size_t num_servos)
      : functions_(std::move(functions)),
        harmonics_(harmonics),
        half_period_mirror_(half_period_mirror),
        ramp_seconds_(ramp_seconds),
        start_phase_(start_phase),
        frequency_hz_(frequency_hz),
        coefficients_(coefficients.begin(), coefficients.end()),
        num_servos_(num_servos) {}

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

  std::vector<JointFunction> functions_;
  int harmonics_;
  bool half_period_mirror_;
  double ramp_seconds_;
  double start_phase_;  // cycles
  double frequency_hz_;
  std::vector<double> coefficients_;  // per function: a0, a1, b1, ..., aN, bN
  size_t num_servos_;
};

}  // namespace

double SineFrequencyHz(const SineParams& params, double gene) {
  const double g = std::clamp(gene, -kPi, kPi);
  const double fraction = (g + kPi) / (2 * kPi);
  return params.min_frequency_hz() *
         std::pow(params.max_frequency_hz() / params.min_frequency_hz(), fraction);
}

std::vector<Gene> DescribeSineGenome(const SineParams& params,
                                         std::span<const std::string> servo_names) {
  std::vector<Gene> genes;
  genes.push_back({"frequency", -kPi, kPi, 0.0});
  for (const JointFunction& f : GroupServos(servo_names, params.symmetric())) {
    genes.push_back({f.name + ".a0", -kPi, kPi, 0.0});
    for (uint32_t n = 1; n <= params.harmonics(); ++n) {
      genes.push_back({f.name + ".a" + std::to_string(n), -kPi, kPi, 0.0});
      genes.push_back({f.name + ".b" + std::to_string(n), -kPi, kPi, 0.0});
    }
  }
  return genes;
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
  return std::unique_ptr<Controller>(new SineController(
      GroupServos(servo_names, params.symmetric()), static_cast<int>(params.harmonics()),
      params.symmetric() && params.half_period_mirror(), params.ramp_seconds(),
      params.start_phase(), SineFrequencyHz(params, genome[0]),
      genome.subspan(1), servo_names.size()));
}

Result<std::vector<double>> LiftSineGenome(const SineParams& params, uint32_t from_harmonics,
                                           std::span<const std::string> servo_names,
                                           std::span<const double> genome) {
  const uint32_t to_harmonics = params.harmonics();
  if (from_harmonics > to_harmonics) {
    return MakeError("cannot lift a sine genome from " + std::to_string(from_harmonics) +
                     " to fewer harmonics (" + std::to_string(to_harmonics) + ")");
  }
  SineParams from = params;
  from.set_harmonics(from_harmonics);
  const size_t expected = DescribeSineGenome(from, servo_names).size();
  const size_t functions = GroupServos(servo_names, params.symmetric()).size();
  if (genome.size() != expected) {
    std::string message = "lifting a sine genome of " + std::to_string(from_harmonics) +
                          " harmonics: expected " + std::to_string(expected) + " genes, got " +
                          std::to_string(genome.size());
    // The usual cause is from_harmonics left at its default of 1 for an N2 or N3 file.
    const size_t stride = functions == 0 ? 0 : (genome.size() - 1) / functions;
    if (!genome.empty() && functions > 0 && (genome.size() - 1) % functions == 0 &&
        stride % 2 == 1 && (stride - 1) / 2 <= to_harmonics) {
      message += " (" + std::to_string(genome.size()) + " genes are " +
                 std::to_string((stride - 1) / 2) + " harmonics: set from_harmonics: " +
                 std::to_string((stride - 1) / 2) + ")";
    }
    return MakeError(message);
  }
  const size_t from_stride = 1 + 2 * from_harmonics, to_stride = 1 + 2 * to_harmonics;
  std::vector<double> lifted(1 + functions * to_stride, 0.0);
  lifted[0] = genome[0];
  for (size_t f = 0; f < functions; ++f) {
    std::copy_n(genome.begin() + 1 + f * from_stride, from_stride,
                lifted.begin() + 1 + f * to_stride);
  }
  return lifted;
}

}  // namespace simloid
