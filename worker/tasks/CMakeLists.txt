# Tasks score episodes (§3.4.4.1); no ODE: they see the world only through TaskObservation.
add_library(simloid_tasks STATIC
  locomotion_tasks.cc
  task_registry.cc)
target_include_directories(simloid_tasks PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_tasks PUBLIC Eigen3::Eigen simloid_proto simloid_common
  PRIVATE simloid_warnings)
