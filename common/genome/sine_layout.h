#pragma once
// The sine controller's genome (worker/controllers/sine_controller.h has the series the genes
// drive). All genes in [-pi, pi], initial value 0:
//   gene 0            "frequency" (the mapping to Hz: SineFrequencyHz in sine_controller.h);
//   then per function (GroupServos order): "<f>.a0", "<f>.a1", "<f>.b1", ..., "<f>.aN", "<f>.bN";
//   then per steered function (controller.sine.steer, in its order): "steer.<f>.c", ".a", ".b".
// Symmetric (§4.2.2): a pair's function is named by the joint without side ("hip_pitch") and its
// genes are the left servo's. Sizes: 1 + F * (1 + 2N) with F = 19 full or 10 symmetric for the
// Bioloid: 31/51/71 symmetric for N = 1/2/3 (table A.1).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/gene.h"
#include "common/genome/servo_groups.h"
#include "common/status.h"
#include "proto/setup.pb.h"

namespace simloid {

std::vector<Gene> DescribeSineGenome(const SineParams& params,
                                     std::span<const std::string> servo_names);

// The functions of params.steer(), in its order: each must be one of `functions`, named once;
// the error names the field, the culprit and the functions there are.
Result<std::vector<JointFunction>> SteeredSineFunctions(const SineParams& params,
                                                        std::span<const JointFunction> functions);

// SteeredSineFunctions for the grouping of these servos, when only its verdict matters.
Status CheckSineSteer(const SineParams& params, std::span<const std::string> servo_names);

// Lifts a genome of `from_harmonics` to params.harmonics() >= from_harmonics by inserting zero
// amplitudes and phases for the new terms; the lifted genome gives identical targets (§4.2.3.2).
Result<std::vector<double>> LiftSineGenome(const SineParams& params, uint32_t from_harmonics,
                                           std::span<const std::string> servo_names,
                                           std::span<const double> genome);

}  // namespace simloid
