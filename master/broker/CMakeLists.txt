# The master's event loop: worker sessions (dispatch rules: master/scheduler), group commit, status; local worker
# processes. Gene layouts come from common/genome: no controller, robot model or ODE.
add_library(simloid_broker STATIC
  master.cc
  status.cc
  local_workers.cc)
target_link_libraries(simloid_broker
  PUBLIC simloid_evolution simloid_scheduler simloid_store simloid_common simloid_proto simloid_auth simloid_metrics cppzmq
  PRIVATE simloid_genome spdlog::spdlog simloid_warnings)
