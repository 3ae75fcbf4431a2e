# Motion generators (chapter 4). No ODE here: the master links this library to know genome
# layouts, so only the robot model (URDF parsing) may come in, never the simulator.
add_library(simloid_controllers STATIC
  controller_registry.cc
  keyframe_controller.cc
  keyframe_export.cc
  keyframes.cc
  model_layout.cc
  neural_controller.cc
  pose_controller.cc
  servo_groups.cc
  sine_controller.cc)
target_include_directories(simloid_controllers PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
# simloid_model (URDF parsing, no ODE) gives a setup's servo names for its genome layout.
target_link_libraries(simloid_controllers PUBLIC simloid_proto simloid_common simloid_model
  PRIVATE simloid_warnings)
