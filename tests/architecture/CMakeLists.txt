# The layering of docs/architecture.md as a test: a forbidden include fails the build's tests.
add_test(NAME architecture.includes
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
# The check must be able to fail: forbidden/ holds files breaking the rules in known ways.
add_test(NAME architecture.includes_self_test
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/forbidden -DEXPECT=12
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
# The same layering at the link: the master's programs carry no ODE, robot model or
# controllers (genome layouts come from common/genome).
foreach(binary evo-master evo-ctl)
  add_test(NAME architecture.${binary}_links_no_worker_code
    COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:${binary}>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_links.cmake)
endforeach()
add_test(NAME architecture.links_self_test
  COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:evo-worker> -DEXPECT_FOUND=ON
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_links.cmake)
