# The master: evolution/ (pure GA), store/ (the only code that includes sqlite3.h), broker/
# (sessions, leases, group commit), and the evo-master / evo-ctl mains.
set(_m ${CMAKE_CURRENT_SOURCE_DIR})

add_library(simloid_evolution STATIC evolution/ga.cc)
target_include_directories(simloid_evolution PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_evolution PUBLIC simloid_proto simloid_common PRIVATE simloid_warnings)

if(EXISTS ${_m}/store/store.cc)
  add_library(simloid_store STATIC store/store.cc)
  target_include_directories(simloid_store PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(simloid_store PUBLIC simloid_common PRIVATE PkgConfig::SQLITE3 simloid_warnings)
endif()

if(TARGET simloid_wire)
  endif()
if(EXISTS ${_m}/broker/master.cc)
  endif()
if(EXISTS ${_m}/broker/master.cc AND TARGET simloid_wire AND TARGET simloid_store)
  add_library(simloid_broker STATIC
    broker/master.cc
    broker/status.cc
    broker/local_workers.cc)
  target_include_directories(simloid_broker PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(simloid_broker
    PUBLIC simloid_evolution simloid_store simloid_wire simloid_common cppzmq spdlog::spdlog
    PRIVATE simloid_warnings)
  # The gene layout comes from the controllers (ODE-free).
  if(TARGET simloid_controllers)
    target_link_libraries(simloid_broker PUBLIC simloid_controllers)
    target_compile_definitions(simloid_broker PRIVATE SIMLOID_HAVE_CONTROLLERS=1)
  endif()

  add_executable(evo-master evo_master_main.cc)
  target_link_libraries(evo-master PRIVATE simloid_broker CLI11::CLI11 simloid_warnings)

  add_executable(evo-ctl evo_ctl_main.cc)
  target_link_libraries(evo-ctl PRIVATE simloid_broker CLI11::CLI11 simloid_warnings)

  if(SIMLOID_BUILD_BENCHMARKS AND EXISTS ${_m}/bench/master_bench.cc)
    add_executable(master_bench bench/master_bench.cc)
    target_link_libraries(master_bench PRIVATE simloid_broker CLI11::CLI11 Threads::Threads simloid_warnings)
  endif()
endif()
