# A bad setup file and a bad override must each exit with code 2 and name what is wrong.
file(WRITE ${DIR}/bad.pbtxt "task {\n  episode_seconds: -3\n}\n")
execute_process(COMMAND ${WORKER} eval --setup ${DIR}/bad.pbtxt
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "bad setup: expected exit code 2, got ${rc}: ${err}")
endif()
if(NOT err MATCHES "bad.pbtxt:2:3: task.episode_seconds: expected")
  message(FATAL_ERROR "bad setup: message does not name file:line:col and field: ${err}")
endif()
execute_process(COMMAND ${WORKER} eval --setup ${DIR}/bad.pbtxt --set task.episode_seconds=x
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--set task.episode_seconds=x")
  message(FATAL_ERROR "bad override: expected exit code 2 naming the override, got ${rc}: ${err}")
endif()
execute_process(COMMAND ${WORKER} eval --setup ${DIR}/does-not-exist.pbtxt
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "does-not-exist.pbtxt")
  message(FATAL_ERROR "missing setup: expected exit code 2 naming the file, got ${rc}: ${err}")
endif()
