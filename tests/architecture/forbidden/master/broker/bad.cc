// Not compiled: known-bad includes for architecture.includes_self_test (4 violations): the
// broker takes genome layouts from common/genome, never from the controllers.
#include <sqlite3.h>

#include "common/genome/genome_layout.h"
#include "master/broker/master.h"
#include "worker/controllers/controller_registry.h"
#include "worker/net/session.h"
#include "worker/sim/world.h"
