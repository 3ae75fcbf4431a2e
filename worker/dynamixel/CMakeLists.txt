# simloid_dynamixel: Dynamixel protocol 1.0 packets, a Bus over a serial port and an AX-12 chain
# emulator on a pseudo-terminal (docs/real-robot.md); no ODE, no ZeroMQ, nothing of worker/.
add_library(simloid_dynamixel STATIC packet.cc bus.cc serial_speed.cc emulator.cc)
target_link_libraries(simloid_dynamixel PUBLIC Threads::Threads PRIVATE simloid_warnings)
target_include_directories(simloid_dynamixel PUBLIC ${CMAKE_SOURCE_DIR})
