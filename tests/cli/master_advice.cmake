# evo-master warns when it adds a run on a setting measured to evolve badly (SetupAdvisories),
# and says nothing for a good one. A sine controller on the sphere task finishes 30 evaluations
# in a fraction of a second, so the master exits on its own.
file(WRITE ${DIR}/advice.pbtxt "")
foreach(case wide narrow)
  file(REMOVE ${DIR}/advice-${case}.db ${DIR}/advice-${case}.db-wal ${DIR}/advice-${case}.db-shm)
  set(sigma0 0.3)
  if(case STREQUAL narrow)
    set(sigma0 0.01)
  endif()
  execute_process(COMMAND ${MASTER} --db ${DIR}/advice-${case}.db --setup ${DIR}/advice.pbtxt
      --set controller.type=sine --set task.type=sphere --set evolution.algorithm=CMA_ES
      --set evolution.cma_es.sigma0=${sigma0} --set evolution.cma_es.max_evaluations=30
      --bind tcp://127.0.0.1:0 --local-workers 1 --exit-when-done
    RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET TIMEOUT 60)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${case}: evo-master exited ${rc}: ${err}")
  endif()
  if(case STREQUAL wide AND NOT err MATCHES "warning run 1: evolution.cma_es.sigma0 0.3 on the sine controller")
    message(FATAL_ERROR "sigma0 0.3 on a sine run: expected the master's warning, got: ${err}")
  endif()
  if(case STREQUAL narrow AND err MATCHES "warning")
    message(FATAL_ERROR "sigma0 0.01 on a sine run: expected no warning, got: ${err}")
  endif()
endforeach()
