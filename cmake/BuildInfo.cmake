# Generates build_info.h (version, compiler and flags, fixed at configure time) and, on every
# build, build_commit.cc (the git commit the sources were built from). Results carry the build
# id because compiler flags such as -march=native change the physics bits, and the commit because
# sources do: taken at configure time it went stale in incremental builds (binaries built many
# commits later still named the commit of their first configure).
string(TOUPPER "${CMAKE_BUILD_TYPE}" _simloid_bt)
set(SIMLOID_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_simloid_bt}}")
string(STRIP "${SIMLOID_CXX_FLAGS}" SIMLOID_CXX_FLAGS)
string(SHA1 _simloid_flags_hash "${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}-${SIMLOID_CXX_FLAGS}-${CMAKE_SYSTEM_PROCESSOR}")
string(SUBSTRING "${_simloid_flags_hash}" 0 8 SIMLOID_FLAGS_HASH)
configure_file(${CMAKE_SOURCE_DIR}/cmake/build_info.h.in ${CMAKE_BINARY_DIR}/generated/simloid/build_info.h @ONLY)

set(SIMLOID_BUILD_COMMIT_CC ${CMAKE_BINARY_DIR}/generated/simloid/build_commit.cc)
# Runs on every build; BuildCommit.cmake rewrites the file only when the commit changed, so an
# unchanged tree recompiles nothing.
add_custom_target(simloid_build_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${SIMLOID_BUILD_COMMIT_CC}
          -DVERSION=${PROJECT_VERSION} -DFLAGS_HASH=${SIMLOID_FLAGS_HASH}
          -P ${CMAKE_SOURCE_DIR}/cmake/BuildCommit.cmake
  BYPRODUCTS ${SIMLOID_BUILD_COMMIT_CC}
  COMMENT "Reading the git commit for the build id" VERBATIM)
