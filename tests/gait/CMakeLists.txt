simloid_add_test(gait_tracker_test
  SOURCES gait_tracker_test.cc
  LIBS simloid_gait)

# Gait figures of shipped gaits, played through the episode (steps vs shuffles).
simloid_add_test(gait_episode_test
  SOURCES gait_episode_test.cc
  LIBS simloid_episode simloid_common)
target_compile_definitions(gait_episode_test PRIVATE
  EVO_WORKER_PATH="$<TARGET_FILE:evo-worker>")
add_dependencies(gait_episode_test evo-worker)
