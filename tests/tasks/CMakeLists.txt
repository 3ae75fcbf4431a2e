simloid_add_test(tasks_test SOURCES tasks_test.cc LIBS simloid_tasks)
