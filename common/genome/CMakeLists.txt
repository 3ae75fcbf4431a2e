# simloid_genome: what the master needs to know of a genome without the worker's code. For now
# the URDF reader that gives only the servo order (servo_names.h).
add_library(simloid_genome STATIC servo_names.cc)
target_link_libraries(simloid_genome PUBLIC simloid_common simloid_proto
  PRIVATE tinyxml2::tinyxml2 simloid_warnings)
