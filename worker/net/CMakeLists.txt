# The wire (envelope encode/decode, the protocol's named constants), shared by master, worker
# and evo-ctl; and the worker side: Session (socket thread, heartbeats, reconnect) and the
# worker-mode process supervisor.
add_library(simloid_wire STATIC wire.cc)
target_include_directories(simloid_wire PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_wire PUBLIC simloid_proto simloid_common cppzmq PRIVATE simloid_warnings)

add_library(simloid_worker_net STATIC session.cc worker_mode.cc)
target_include_directories(simloid_worker_net PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_worker_net PUBLIC simloid_wire spdlog::spdlog Threads::Threads
  PRIVATE simloid_warnings)
if(TARGET simloid_episode)
  target_link_libraries(simloid_worker_net PUBLIC simloid_episode)
  target_compile_definitions(simloid_worker_net PRIVATE SIMLOID_HAVE_EPISODE=1)
endif()
