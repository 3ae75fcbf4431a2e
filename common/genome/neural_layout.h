#pragma once
// The neural oscillator's genome (worker/controllers/neural_controller.h has the net the genes
// drive). All genes in [-4, 4]: "osc.w11", "osc.w12", "osc.w21", "osc.w22" (initial values 1.1,
// 0.7, -0.7, 1.1: an oscillating net, §4.3.5), then per function in GroupServos order "<f>.w1",
// "<f>.w2", "<f>.theta" (initial 0). Symmetric (§4.3.4): a pair's function is named by the joint
// without side and holds the left servo's weights. 4 + 19 * 3 = 61 genes full, 4 + 10 * 3 = 34
// symmetric for the Bioloid.
#include <span>
#include <string>
#include <vector>

#include "common/gene.h"
#include "proto/setup.pb.h"

namespace simloid {

std::vector<Gene> DescribeNeuralGenome(const NeuralParams& params,
                                       std::span<const std::string> servo_names);

}  // namespace simloid
