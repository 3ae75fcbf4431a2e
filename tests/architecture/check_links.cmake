# Fails when BINARY carries the physics or the worker's code: the master's programs take genome
# layouts from common/genome, and an include check alone would miss a link line that brings the
# controllers, the robot model or ODE back in.
#   cmake -DBINARY=<file> [-DEXPECT_FOUND=ON] -P check_links.cmake
# EXPECT_FOUND=ON instead requires both kinds of finding (the self-test runs it on evo-worker,
# so this check is known to be able to fail).
if(NOT BINARY)
  message(FATAL_ERROR "usage: cmake -DBINARY=<file> [-DEXPECT_FOUND=ON] -P check_links.cmake")
endif()

execute_process(COMMAND ldd ${BINARY} OUTPUT_VARIABLE libraries RESULT_VARIABLE ldd_failed)
if(ldd_failed)
  message(FATAL_ERROR "ldd ${BINARY} failed (${ldd_failed})")
endif()
string(REGEX MATCHALL "libode[^ \t\n]*" ode "${libraries}")

# Mangled names: namespace simloid::sim (the robot model and the simulator), the controller
# factories (worker/controllers), ODE itself should it be linked statically.
execute_process(COMMAND nm --defined-only ${BINARY}
                COMMAND grep -m 5 -E "_ZN7simloid3sim|_ZN7simloid[0-9]+Create[A-Za-z]*Controller|dWorldCreate"
                OUTPUT_VARIABLE symbols RESULT_VARIABLE grep_result)
if(grep_result GREATER 1)
  message(FATAL_ERROR "nm ${BINARY} | grep failed (${grep_result})")
endif()

if(EXPECT_FOUND)
  if(NOT ode OR NOT symbols)
    message(FATAL_ERROR "expected ${BINARY} to link ODE and worker code; ldd found '${ode}', "
                        "nm found '${symbols}'")
  endif()
  message(STATUS "${BINARY}: found ${ode} and worker symbols, as expected")
  return()
endif()
if(ode)
  message(FATAL_ERROR "${BINARY} links ${ode}: the master's programs carry no physics")
endif()
if(symbols)
  message(FATAL_ERROR "${BINARY} holds worker code (robot model, simulator or controllers), "
                      "first symbols:\n${symbols}")
endif()
message(STATUS "${BINARY}: no ODE, robot model or controller code")
