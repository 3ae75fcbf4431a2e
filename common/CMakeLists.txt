# common: what master, worker and evo-ctl share, with no ODE and no SQLite: setup loading, genome
# files, genes, JSON, seeds, Status, and the shared contract layer's code, common/wire.h (the
# envelope encode/decode and the protocol's named constants). The wire code lives here rather
# than in proto/ because it is our code, held to our warnings, and returns common's Status;
# proto/ holds only the .proto files and protoc's output.
#
# simloid_common also carries the project's include root (includes are spelled from it:
# "common/status.h", "worker/sim/world.h") and the generated build_info.h; every library links
# simloid_common, so every library gets both.
#
# The default setup is compiled in so every binary starts from the same values.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/default_setup.pbtxt SIMLOID_DEFAULT_SETUP_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/default_setup.cc.in
  ${CMAKE_CURRENT_BINARY_DIR}/default_setup.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS default_setup.pbtxt)

add_library(simloid_common STATIC
  setup_loader.cc
  setup_cli.cc
  setup_files.cc
  genome_file.cc
  json_io.cc
  wire.cc
  xml_error.cc
  ${CMAKE_CURRENT_BINARY_DIR}/default_setup.cc
  ${SIMLOID_BUILD_COMMIT_CC})
add_dependencies(simloid_common simloid_build_commit)
target_include_directories(simloid_common PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_common PUBLIC simloid_proto CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto tinyxml2::tinyxml2 simloid_warnings)
target_compile_definitions(simloid_common PRIVATE
  SIMLOID_MODELS_DIR="${CMAKE_SOURCE_DIR}/worker/models")
add_subdirectory(auth)
add_subdirectory(genome)
