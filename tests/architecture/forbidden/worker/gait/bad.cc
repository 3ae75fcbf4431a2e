// Not compiled: a known-bad include for architecture.includes_self_test (1 violation): the
// gait figures see samples, not the world.
#include "worker/sim/world.h"
