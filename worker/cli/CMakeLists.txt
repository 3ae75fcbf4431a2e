# evo-worker: the subcommands and worker mode (worker_mode.cc: the process supervisor joining
# Session to the episode runner). main.cc declares every command's options and is the one source
# that includes CLI11 (commands.h says why).
add_executable(evo-worker
  main.cc
  ax12_bus_cmd.cc
  bench_cmd.cc
  controller_cmd.cc
  eval_cmd.cc
  replay_output.cc
  export_keyframes_cmd.cc
  genome_cmd.cc
  robot_cmd.cc
  robustness_cmd.cc
  serve_cmd.cc
  view_cmd.cc
  worker_mode.cc
  worker_mode_cmd.cc)
target_link_libraries(evo-worker PRIVATE simloid_episode simloid_gait simloid_worker_net simloid_remote simloid_dynamixel simloid_controllers
  simloid_robot simloid_viewer simloid_common simloid_auth CLI11::CLI11 spdlog::spdlog simloid_warnings)
