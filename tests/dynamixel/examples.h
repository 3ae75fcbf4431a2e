#pragma once
// The e-Manual's protocol 1.0 example packets (Robotis e-Manual, "DYNAMIXEL Protocol 1.0",
// ROBOTIS-GIT/emanual docs/en/dxl/protocol1.md: the PING, READ, WRITE and SYNC_WRITE examples).
// Each checksum was recomputed as ~(ID + LENGTH + INSTRUCTION/ERROR + params) & 0xFF before it
// was copied here, and packet_test.cc recomputes them again.
#include <cstdint>
#include <vector>

namespace simloid::dynamixel::examples {

// PING id 1, and its status (no error).
inline const std::vector<uint8_t> kPing = {0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB};
inline const std::vector<uint8_t> kPingStatus = {0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC};
// READ id 1, address 0x2B (Present Temperature), 1 byte; the status reads 0x20 = 32 °C.
inline const std::vector<uint8_t> kReadTemperature = {0xFF, 0xFF, 0x01, 0x04,
                                                      0x02, 0x2B, 0x01, 0xCC};
inline const std::vector<uint8_t> kReadTemperatureStatus = {0xFF, 0xFF, 0x01, 0x03,
                                                            0x00, 0x20, 0xDB};
// WRITE id 1, address 3 (ID) := 0.
inline const std::vector<uint8_t> kWriteId = {0xFF, 0xFF, 0x01, 0x04, 0x03, 0x03, 0x00, 0xF4};
// SYNC_WRITE to address 0x1E (Goal Position), 4 bytes each (goal, speed) for ids 0..3:
// id 0: 0x010, 0x150; id 1: 0x220, 0x360; id 2: 0x030, 0x170; id 3: 0x220, 0x380.
inline const std::vector<uint8_t> kSyncWrite = {
    0xFF, 0xFF, 0xFE, 0x18, 0x83, 0x1E, 0x04, 0x00, 0x10, 0x00, 0x50, 0x01, 0x01, 0x20,
    0x02, 0x60, 0x03, 0x02, 0x30, 0x00, 0x70, 0x01, 0x03, 0x20, 0x02, 0x80, 0x03, 0x12};

}  // namespace simloid::dynamixel::examples
