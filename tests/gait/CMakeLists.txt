simloid_add_test(gait_tracker_test
  SOURCES gait_tracker_test.cc
  LIBS simloid_gait)
