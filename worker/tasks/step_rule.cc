#include "worker/tasks/step_rule.h"

#include <algorithm>

namespace simloid {
namespace {

// The share of a lower bound reached: 1 at or above it.
double Reached(double value, double bound) {
  if (bound <= 0) return 1;
  return std::clamp(value / bound, 0.0, 1.0);
}

}  // namespace

bool StepRuleActive(const StepRule& rule) {
  return rule.min_swing_clearance_m() > 0 || rule.min_steps_per_second() > 0 ||
         rule.min_alternation() > 0 || rule.max_slip_fraction() > 0;
}

double StepFactor(const StepRule& rule, const gait::GaitFigures& g) {
  if (!StepRuleActive(rule)) return 1;
  const double clearance = std::min(g.left.median_clearance_m, g.right.median_clearance_m);
  const double steps = std::min(g.left.steps_per_second, g.right.steps_per_second);
  const double slip = std::max(g.left.slip, g.right.slip);
  double factor = Reached(clearance, rule.min_swing_clearance_m()) *
                  Reached(steps, rule.min_steps_per_second()) *
                  Reached(g.alternation, rule.min_alternation());
  const double max_slip = rule.max_slip_fraction();
  if (max_slip > 0 && max_slip < 1 && slip > max_slip)
    factor *= std::clamp((1 - slip) / (1 - max_slip), 0.0, 1.0);
  const double floor = std::clamp(rule.min_factor(), 0.0, 1.0);
  return floor + (1 - floor) * factor;
}

}  // namespace simloid
