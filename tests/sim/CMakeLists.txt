simloid_add_test(world_test SOURCES world_test.cc LIBS simloid_sim simloid_common)
simloid_add_test(creep_test SOURCES creep_test.cc LIBS simloid_sim simloid_common)
