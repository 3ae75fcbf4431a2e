# Fails when product code includes what its layer may not (docs/architecture.md has the table).
#   cmake -DROOT=<source dir> -P check_includes.cmake
# scans ROOT/{common,proto,viewer,worker,master}; -DEXPECT=N instead requires exactly N violations (the
# self-test runs it on a folder of known-bad files, so this check is known to be able to fail).
if(NOT ROOT)
  message(FATAL_ERROR "usage: cmake -DROOT=<source dir> [-DEXPECT=N] -P check_includes.cmake")
endif()

# Every include of every file, as "path>header" pairs (paths relative to ROOT).
set(pairs)
set(scanned 0)
foreach(dir common proto viewer worker master)
  file(GLOB_RECURSE files RELATIVE ${ROOT} ${ROOT}/${dir}/*.h ${ROOT}/${dir}/*.hpp
       ${ROOT}/${dir}/*.cc ${ROOT}/${dir}/*.cc.in)
  foreach(file IN LISTS files)
    math(EXPR scanned "${scanned} + 1")
    file(STRINGS ${ROOT}/${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"].*" "\\1" header "${line}")
      list(APPEND pairs "${file}>${header}")
    endforeach()
  endforeach()
endforeach()

set(violations 0)
# forbid(FILES re [EXCEPT re] INCLUDES re [UNLESS re] WHY text): files matching FILES (but not
# EXCEPT) may not include headers matching INCLUDES (but not UNLESS).
function(forbid)
  cmake_parse_arguments(R "" "FILES;EXCEPT;INCLUDES;UNLESS;WHY" "" ${ARGN})
  set(count ${violations})
  foreach(pair IN LISTS pairs)
    string(REGEX REPLACE ">.*" "" file "${pair}")
    string(REGEX REPLACE "^[^>]*>" "" header "${pair}")
    if(file MATCHES "${R_FILES}" AND header MATCHES "${R_INCLUDES}"
       AND NOT (R_EXCEPT AND file MATCHES "${R_EXCEPT}")
       AND NOT (R_UNLESS AND header MATCHES "${R_UNLESS}"))
      message("${file}: includes ${header}: ${R_WHY}")
      math(EXPR count "${count} + 1")
    endif()
  endforeach()
  set(violations ${count} PARENT_SCOPE)
endfunction()

forbid(FILES "^common/" INCLUDES "^(worker|master)/"
       WHY "common is below master and worker")
forbid(FILES "^common/" EXCEPT "^common/auth/" INCLUDES "^zmq"
       WHY "common has no sockets: they belong to worker/net and master/ (common/auth: keys, ZAP)")
forbid(FILES "^master/" INCLUDES "^worker/"
       WHY "the master links no worker code (genome layouts are in common/genome, shared code goes to common/)")
forbid(FILES "^worker/" INCLUDES "^master/"
       WHY "the worker never depends on the master")
forbid(FILES "." EXCEPT "^worker/sim/" INCLUDES "^ode/"
       WHY "only the sim library (worker/sim) includes ODE")
forbid(FILES "." EXCEPT "^master/store/" INCLUDES "^sqlite3\\.h$"
       WHY "only master/store includes SQLite")
forbid(FILES "^worker/(robot|controllers|tasks)/" INCLUDES "^worker/(sim|episode|net|cli)/"
       WHY "robot, controllers and tasks stay ODE-free: they are tested and reused without a world")
forbid(FILES "^worker/gait/" INCLUDES "^(worker/|proto/|master/|ode/|zmq|sqlite3|httplib)" UNLESS "^worker/gait/"
       WHY "the gait figures are pure: samples in, figures out (the episode feeds them from the world)")
forbid(FILES "^worker/dynamixel/" INCLUDES "^(worker/|proto/|master/|ode/|zmq|sqlite3|httplib)" UNLESS "^worker/dynamixel/"
       WHY "the Dynamixel bus and emulator are bytes and a serial port: no physics, network or other worker code")
forbid(FILES "^worker/(robot|sim|controllers|tasks|episode)/" INCLUDES "^(zmq|worker/net/)"
       WHY "the episode side knows nothing of the network")
forbid(FILES "^worker/remote/" INCLUDES "^(zmq|worker/net/)"
       WHY "evo-worker serve speaks plain TCP to controllers; the master's protocol is not its business")
forbid(FILES "^master/evolution/" INCLUDES "^(master/(store|broker)/|zmq|sqlite3)"
       WHY "the GA is pure: no store, no network")
forbid(FILES "^master/scheduler/" INCLUDES "^(master/(store|broker|evolution|metrics)/|common/|proto/|zmq|sqlite3|spdlog)"
       WHY "the scheduler holds the dispatch rules alone: no sockets, store, logging or messages (time comes in as arguments)")
forbid(FILES "^master/store/" INCLUDES "^master/(evolution|broker)/"
       WHY "the store knows rows, not the GA or the broker")
forbid(FILES "^viewer/" INCLUDES "^(worker|master)/|^(ode/|sqlite3|zmq|httplib)"
       WHY "the viewer pages are shared by evo-worker and the master: no physics, database or network")
forbid(FILES "." EXCEPT "^master/(web|metrics)/" INCLUDES "^httplib\\.h$"
       WHY "only master/web and master/metrics speak HTTP")
forbid(FILES "." EXCEPT "^worker/cli/" INCLUDES "^worker/cli/"
       WHY "no library includes the evo-worker binary's files")

if(DEFINED EXPECT)
  if(NOT violations EQUAL EXPECT)
    message(FATAL_ERROR "expected ${EXPECT} forbidden includes in ${ROOT}, found ${violations}")
  endif()
elseif(violations GREATER 0)
  message(FATAL_ERROR "${violations} forbidden include(s) in ${scanned} files")
elseif(scanned LESS 20)
  message(FATAL_ERROR "only ${scanned} files under ${ROOT}: wrong ROOT?")
endif()
message(STATUS "${scanned} files, ${violations} forbidden includes")
