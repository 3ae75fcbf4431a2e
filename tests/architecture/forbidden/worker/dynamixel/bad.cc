// Not compiled: known-bad includes for architecture.includes_self_test (2 violations): the
// Dynamixel library reaching for the physics and the network.
#include <zmq.h>
#include "worker/sim/world.h"
