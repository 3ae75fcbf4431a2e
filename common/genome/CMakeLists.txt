# simloid_genome: every controller's genome layout and genome lifting, the servo grouping they
# rest on, and a URDF reader that gives only the servo order. The master links this instead of
# the controllers, so it carries no motion code, robot model or simulator; the controllers
# (worker/controllers) build their genomes from the same functions.
add_library(simloid_genome STATIC
  genome_layout.cc
  neural_layout.cc
  servo_groups.cc
  servo_names.cc
  sine_layout.cc)
target_link_libraries(simloid_genome PUBLIC simloid_common simloid_proto
  PRIVATE tinyxml2::tinyxml2 simloid_warnings)
