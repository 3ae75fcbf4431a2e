// Not compiled: known-bad includes for architecture.includes_self_test (2 violations): the
// scheduler may not see sockets or the store.
#include <zmq.hpp>

#include "master/store/store.h"
