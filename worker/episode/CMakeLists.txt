# One episode: setup + genome + seed -> fitness, joining the world, a controller and a task;
# replay.cc records it for the viewers.
add_library(simloid_episode STATIC episode.cc replay.cc)
target_link_libraries(simloid_episode
  PUBLIC simloid_sim simloid_controllers simloid_tasks simloid_gait simloid_common
  PRIVATE simloid_warnings)
