// Not compiled: a known-bad include for architecture.includes_self_test (1 violation): the
// master links common/genome, so its URDF reader may not lean on the worker's full parser.
#include "common/genome/servo_names.h"
#include "worker/robot/robot_model.h"
