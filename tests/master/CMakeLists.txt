simloid_add_test(evolution_test SOURCES evolution_test.cc LIBS simloid_evolution)
simloid_add_test(cma_es_test SOURCES cma_es_test.cc LIBS simloid_evolution)
simloid_add_test(store_test SOURCES store_test.cc LIBS simloid_store PkgConfig::SQLITE3)
simloid_add_test(scheduler_test SOURCES scheduler_test.cc LIBS simloid_scheduler)
