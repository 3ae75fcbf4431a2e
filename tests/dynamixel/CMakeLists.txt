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
