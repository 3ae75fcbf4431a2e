# simloid_gait: gait figures from per-step samples (docs/gait-figures.md); pure, no ODE: the episode feeds it.
add_library(simloid_gait STATIC gait_tracker.cc gait_json.cc)
target_link_libraries(simloid_gait
  PUBLIC simloid_common Eigen3::Eigen
  PRIVATE simloid_warnings)
