# Dynamixel protocol 1.0: packets, the AX-12 chain emulator, and the Bus over a real pty.
simloid_add_test(dynamixel_packet_test
  SOURCES packet_test.cc
  LIBS simloid_dynamixel)
simloid_add_test(dynamixel_emulator_test
  SOURCES emulator_test.cc
  LIBS simloid_dynamixel)
simloid_add_test(dynamixel_bus_test
  SOURCES bus_test.cc
  LIBS simloid_dynamixel)

# evo-worker ax12-bus --pty, run as a process.
simloid_add_test(dynamixel_ax12_bus_cli_test
  SOURCES ax12_bus_cli_test.cc
  LIBS simloid_dynamixel)
target_compile_definitions(dynamixel_ax12_bus_cli_test PRIVATE
  EVO_WORKER_PATH="$<TARGET_FILE:evo-worker>")
add_dependencies(dynamixel_ax12_bus_cli_test evo-worker)
