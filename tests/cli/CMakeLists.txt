# Every binary answers --help and --version (cmake_template's smoke tests), and bad usage
# exits 2.
foreach(bin evo-worker evo-master evo-ctl)
  add_test(NAME cli.${bin}.help COMMAND ${bin} --help)
  add_test(NAME cli.${bin}.version COMMAND ${bin} --version)
  set_tests_properties(cli.${bin}.version PROPERTIES PASS_REGULAR_EXPRESSION "${bin} [0-9]+\\.[0-9]+")
  add_test(NAME cli.${bin}.bad_option COMMAND ${bin} --no-such-option)
  set_tests_properties(cli.${bin}.bad_option PROPERTIES WILL_FAIL TRUE)
endforeach()
# Bad setup input: exit code 2 and a message naming the file (checked by the script).
add_test(NAME cli.evo-worker.bad_setup_exit_code
  COMMAND ${CMAKE_COMMAND} -DWORKER=$<TARGET_FILE:evo-worker> -DDIR=${CMAKE_CURRENT_BINARY_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_setup.cmake)
# The master's warning on a setting measured to fail, printed when it adds the run.
add_test(NAME cli.evo-master.warns_on_a_wide_sigma0_for_sine
  COMMAND ${CMAKE_COMMAND} -DMASTER=$<TARGET_FILE:evo-master> -DDIR=${CMAKE_CURRENT_BINARY_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/master_advice.cmake)
add_test(NAME cli.evo-worker.dump_setup
  COMMAND evo-worker eval --setup ${CMAKE_SOURCE_DIR}/deploy/setups/stand.pbtxt
          --set seed=77 --dump-setup)
set_tests_properties(cli.evo-worker.dump_setup PROPERTIES PASS_REGULAR_EXPRESSION "seed: 77")
# Without physics a steered gait's heading reads 0: the command says so rather than let its rows
# pass for what the robot plays.
add_test(NAME cli.evo-worker.controller_says_a_steered_gait_plays_open_loop
  COMMAND evo-worker controller --setup ${CMAKE_SOURCE_DIR}/deploy/setups/steer-sine-n2.pbtxt
          --genome ${CMAKE_SOURCE_DIR}/deploy/gaits/forward-sine-n2-steer.genome --seconds 0.1)
set_tests_properties(cli.evo-worker.controller_says_a_steered_gait_plays_open_loop PROPERTIES
  PASS_REGULAR_EXPRESSION "reads 0 here, so these are the open-loop targets")
# scripts/bench-gaits at a toy budget: rows for both algorithms, robust setups stored whole, the
# best, mean and picked genomes checked in the suite, and scripts/pick-gait on bad input.
add_test(NAME cli.bench_gaits_smoke
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_gaits_smoke.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(cli.bench_gaits_smoke PROPERTIES TIMEOUT 600)
# The build id's commit is the sources' at build time, -dirty with uncommitted changes.
add_test(NAME cli.build_id_names_the_commit
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_id.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:evo-worker>)
