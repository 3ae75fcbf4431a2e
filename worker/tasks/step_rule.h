#pragma once
// The stepping rule (setup task.step_rule): how much of a locomotion score an episode keeps
// given whether it walked. Pure: gait figures in, a factor out.
#include "proto/setup.pb.h"
#include "worker/gait/gait_tracker.h"

namespace simloid {

// Whether any bound of the rule is set (a rule with none leaves every score as it is).
bool StepRuleActive(const StepRule& rule);

// The factor in [0, 1] on a positive forward, sideways or turn score: the product over the set
// bounds of the share reached (proto/setup.proto, StepRule), each from the worse foot. 1 when the
// rule is off.
double StepFactor(const StepRule& rule, const gait::GaitFigures& figures);

}  // namespace simloid
