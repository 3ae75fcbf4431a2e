# simloid_robot: URDF -> immutable RobotModel and the AX-12 units, no ODE (the simulator and the
# controllers build on it; the master reads servo names through common/genome instead).
add_library(simloid_robot STATIC robot_model.cc setup_model.cc)
target_link_libraries(simloid_robot PUBLIC simloid_common Eigen3::Eigen
  PRIVATE tinyxml2::tinyxml2 simloid_warnings)
