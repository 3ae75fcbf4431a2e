# Generates build_info.h: version, git commit, compiler and flags. Results carry this id because
# compiler flags such as -march=native change the physics bits.
execute_process(
  COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE SIMLOID_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SIMLOID_GIT_COMMIT)
  set(SIMLOID_GIT_COMMIT "unknown")
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _simloid_bt)
set(SIMLOID_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_simloid_bt}}")
string(STRIP "${SIMLOID_CXX_FLAGS}" SIMLOID_CXX_FLAGS)
string(SHA1 _simloid_flags_hash "${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}-${SIMLOID_CXX_FLAGS}-${CMAKE_SYSTEM_PROCESSOR}")
string(SUBSTRING "${_simloid_flags_hash}" 0 8 SIMLOID_FLAGS_HASH)
set(SIMLOID_BUILD_ID "${PROJECT_VERSION}+${SIMLOID_GIT_COMMIT}.${SIMLOID_FLAGS_HASH}")
configure_file(${CMAKE_SOURCE_DIR}/cmake/build_info.h.in ${CMAKE_BINARY_DIR}/generated/simloid/build_info.h @ONLY)
