# simloid_sim: the ODE world, servo model and sensors; the only library that includes ode.h.
add_library(simloid_sim STATIC world.cc randomization.cc)
target_link_libraries(simloid_sim
  PUBLIC simloid_robot simloid_common simloid_proto Eigen3::Eigen
  PRIVATE PkgConfig::ODE simloid_warnings)
