#include "common/genome/sine_layout.h"

#include <algorithm>
#include <numbers>

namespace simloid {
namespace {

constexpr double kPi = std::numbers::pi;

}  // namespace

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
  for (const std::string& name : params.steer()) {
    for (const char* term : {".c", ".a", ".b"})
      genes.push_back({"steer." + name + term, -kPi, kPi, 0.0});
  }
  return genes;
}

Result<std::vector<JointFunction>> SteeredSineFunctions(const SineParams& params,
                                                        std::span<const JointFunction> functions) {
  std::vector<JointFunction> steered;
  for (const std::string& name : params.steer()) {
    auto it = std::find_if(functions.begin(), functions.end(),
                           [&](const JointFunction& f) { return f.name == name; });
    if (it == functions.end()) {
      std::string known;
      for (const JointFunction& f : functions) known += (known.empty() ? "" : ", ") + f.name;
      return MakeError("controller.sine.steer: '" + name + "' is not a joint function of this " +
                       std::string(params.symmetric() ? "symmetric " : "") +
                       "controller (expected one of: " + known + ")");
    }
    if (std::find_if(steered.begin(), steered.end(),
                     [&](const JointFunction& f) { return f.name == name; }) != steered.end())
      return MakeError("controller.sine.steer: '" + name + "' is named twice");
    steered.push_back(*it);
  }
  return steered;
}

Status CheckSineSteer(const SineParams& params, std::span<const std::string> servo_names) {
  auto steered = SteeredSineFunctions(params, GroupServos(servo_names, params.symmetric()));
  if (!steered) return steered.error();
  return Status::Ok();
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
  const size_t steer_genes = 3 * static_cast<size_t>(params.steer_size());
  const size_t expected = DescribeSineGenome(from, servo_names).size();
  const size_t functions = GroupServos(servo_names, params.symmetric()).size();
  // An open-loop gait (no steer genes) may seed a steered one: its steering starts at zero,
  // which plays the open-loop gait's bits.
  if (steer_genes > 0 && genome.size() == expected - steer_genes) {
    std::vector<double> padded(genome.begin(), genome.end());
    padded.resize(expected, 0.0);
    return LiftSineGenome(params, from_harmonics, servo_names, padded);
  }
  if (genome.size() != expected) {
    std::string message = "lifting a sine genome of " + std::to_string(from_harmonics) +
                          " harmonics: expected " + std::to_string(expected) + " genes, got " +
                          std::to_string(genome.size());
    // The usual cause is from_harmonics left at its default of 1 for an N2 or N3 file.
    const size_t stride = functions == 0 ? 0 : (genome.size() - 1) / functions;
    if (!genome.empty() && functions > 0 && (genome.size() - 1) % functions == 0 &&
        stride % 2 == 1 && (stride - 1) / 2 <= to_harmonics) {
      message += " (" + std::to_string(genome.size()) + " genes are " +
                 std::to_string((stride - 1) / 2) +
                 " harmonics: set from_harmonics: " + std::to_string((stride - 1) / 2) + ")";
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
  lifted.insert(lifted.end(), genome.end() - static_cast<std::ptrdiff_t>(steer_genes),
                genome.end());
  return lifted;
}

}  // namespace simloid
