# Motion generators (chapter 4). Their genome layouts live in common/genome (simloid_genome),
# which the master links without this library. No ODE here: the AX-12 units of the robot model
# (keyframes) come in, never the simulator.
add_library(simloid_controllers STATIC
  controller_registry.cc
  keyframe_controller.cc
  keyframe_export.cc
  keyframes.cc
  neural_controller.cc
  pose_controller.cc
  sine_controller.cc)
target_link_libraries(simloid_controllers PUBLIC simloid_genome simloid_robot simloid_common
  simloid_proto PRIVATE simloid_warnings)
