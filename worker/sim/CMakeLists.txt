# simloid_model: URDF -> immutable RobotModel, no ODE (the master links it for servo names).
add_library(simloid_model STATIC robot_model.cc)
target_include_directories(simloid_model PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_model PUBLIC Eigen3::Eigen PRIVATE tinyxml2::tinyxml2 simloid_warnings)

# simloid_sim: the ODE world; the only library that includes ode.h.
add_library(simloid_sim STATIC world.cc)
target_include_directories(simloid_sim PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_sim
  PUBLIC simloid_model simloid_proto Eigen3::Eigen
  PRIVATE PkgConfig::ODE simloid_warnings)
