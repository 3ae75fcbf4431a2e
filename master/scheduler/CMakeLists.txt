# The dispatch rules (leases, expiry, backups, re-queue, credit) without sockets, store or
# clock: the broker asks it what to send and tests drive it with made-up times.
add_library(simloid_scheduler STATIC scheduler.cc)
target_include_directories(simloid_scheduler PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(simloid_scheduler PRIVATE simloid_warnings)
