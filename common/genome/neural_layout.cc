#include "common/genome/neural_layout.h"

#include "common/genome/servo_groups.h"

namespace simloid {
namespace {

constexpr double kWeightLimit = 4.0;  // covers tanh's useful operating range (§4.3.5)
constexpr double kInitialWeights[4] = {1.1, 0.7, -0.7, 1.1};  // §4.3.5

}  // namespace

std::vector<Gene> DescribeNeuralGenome(const NeuralParams& params,
                                       std::span<const std::string> servo_names) {
  std::vector<Gene> genes;
  const char* const names[4] = {"osc.w11", "osc.w12", "osc.w21", "osc.w22"};
  for (int i = 0; i < 4; ++i)
    genes.push_back({names[i], -kWeightLimit, kWeightLimit, kInitialWeights[i]});
  for (const JointFunction& f : GroupServos(servo_names, params.symmetric())) {
    genes.push_back({f.name + ".w1", -kWeightLimit, kWeightLimit, 0.0});
    genes.push_back({f.name + ".w2", -kWeightLimit, kWeightLimit, 0.0});
    genes.push_back({f.name + ".theta", -kWeightLimit, kWeightLimit, 0.0});
  }
  return genes;
}

}  // namespace simloid
