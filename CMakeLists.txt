cmake_minimum_required(VERSION 3.25)
project(simloid_evo VERSION 0.1.0 LANGUAGES C CXX)

# Every dependency comes from Debian's packages (scripts/bootstrap); nothing is downloaded here.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# All programs in one folder: evo-master finds evo-worker next to itself for --local-workers.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(SIMLOID_WERROR "Treat warnings as errors (CI builds)" OFF)
option(SIMLOID_BUILD_TESTS "Build the GoogleTest suite" ON)

# Warnings live on an INTERFACE target that our own targets link, never on global flags, so
# generated protobuf code can be held to a looser standard than ours.
add_library(simloid_warnings INTERFACE)
# -Wshadow: a name that hides a parameter, member or outer local reads as the one it hides.
target_compile_options(simloid_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(SIMLOID_WERROR)
  target_compile_options(simloid_warnings INTERFACE -Werror)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(cppzmq REQUIRED)
find_package(Protobuf REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of setup files (common/setup_files.h)
find_package(Threads REQUIRED)

# ODE must be the double-precision build: the determinism tests compare bits and the servo
# model's small friction torques vanish in single precision.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_LIBRARIES PkgConfig::ODE)
check_cxx_source_compiles("
#include <ode/ode.h>
static_assert(sizeof(dReal) == sizeof(double), \"ODE is not double precision\");
int main() { return 0; }" SIMLOID_ODE_IS_DOUBLE)
unset(CMAKE_REQUIRED_LIBRARIES)
if(NOT SIMLOID_ODE_IS_DOUBLE)
  message(FATAL_ERROR "ODE must be built with double precision (Debian's libode-dev is).")
endif()

# The build id travels with every result: physics bits are only repeatable for one build.
include(cmake/BuildInfo.cmake)

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(viewer)
add_subdirectory(worker)
add_subdirectory(master)

include(cmake/Install.cmake)

if(SIMLOID_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
