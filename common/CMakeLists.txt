# common: no ODE, no SQLite. Setup loading, genome files, JSON, seeds.
# The default setup is compiled in so every binary starts from the same values.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/default_setup.pbtxt SIMLOID_DEFAULT_SETUP_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/default_setup.cc.in
  ${CMAKE_CURRENT_BINARY_DIR}/default_setup.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS default_setup.pbtxt)

add_library(simloid_common STATIC
  setup_loader.cc
  setup_cli.cc
  genome_file.cc
  json.cc
  ${CMAKE_CURRENT_BINARY_DIR}/default_setup.cc)
target_include_directories(simloid_common PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(simloid_common PUBLIC simloid_proto CLI11::CLI11 PRIVATE simloid_warnings)
target_compile_definitions(simloid_common PRIVATE
  SIMLOID_MODELS_DIR="${CMAKE_SOURCE_DIR}/worker/models")
