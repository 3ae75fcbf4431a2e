# The worker's Session against a real ROUTER socket that the test drives as the master would.
simloid_add_test(session_test SOURCES session_test.cc LIBS simloid_worker_net cppzmq)
