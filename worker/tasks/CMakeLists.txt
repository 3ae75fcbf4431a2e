# Tasks score episodes (§3.4.4.1); no ODE: they see the world only through TaskObservation.
add_library(simloid_tasks STATIC
  locomotion_tasks.cc
  step_rule.cc
  task_registry.cc)
target_link_libraries(simloid_tasks PUBLIC simloid_common simloid_proto simloid_gait Eigen3::Eigen
  PRIVATE simloid_warnings)
