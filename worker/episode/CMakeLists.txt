add_library(simloid_episode STATIC episode.cc)
target_include_directories(simloid_episode PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_episode
  PUBLIC simloid_common simloid_sim simloid_controllers simloid_tasks
  PRIVATE simloid_warnings)
