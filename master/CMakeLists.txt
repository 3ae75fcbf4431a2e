# The master: evolution/ (the pure GA), store/ (the only code that includes sqlite3.h),
# scheduler/ (the dispatch rules, socket-free), broker/ (sessions, group commit), web/ (the HTTP view and reports), and the thin evo-master /
# evo-ctl mains.
add_subdirectory(evolution)
add_subdirectory(store)
add_subdirectory(metrics)
add_subdirectory(scheduler)
add_subdirectory(broker)
add_subdirectory(bench)
add_subdirectory(web)

add_executable(evo-master evo_master_main.cc)
target_link_libraries(evo-master PRIVATE simloid_broker simloid_web simloid_common CLI11::CLI11
  spdlog::spdlog simloid_warnings)

add_executable(evo-ctl evo_ctl_main.cc)
target_link_libraries(evo-ctl PRIVATE simloid_broker simloid_store simloid_web simloid_common CLI11::CLI11
  cppzmq simloid_warnings)
