# The layering of docs/architecture.md as a test: a forbidden include fails the build's tests.
add_test(NAME architecture.includes
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
# The check must be able to fail: forbidden/ holds files breaking the rules in known ways.
add_test(NAME architecture.includes_self_test
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/forbidden -DEXPECT=8
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
