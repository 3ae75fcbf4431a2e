#pragma once
// An AX-12 chain that answers Dynamixel protocol 1.0 packets byte for byte as the servos do, so
// the Bus (and later the tools that play a genome on the robot) can be tested without one.
// Chain is pure (bytes in, bytes out, time passed in); PtyEmulator serves a Chain on a
// pseudo-terminal whose slave path a Bus opens like /dev/ttyUSB0.
//
// Motion is a stand-in, not the simulator's servo model (worker/sim, docs/servo.md): with torque
// on, Present Position slews toward Goal Position at Moving Speed (0.111 rpm a unit; 0, or more
// than the motor gives, means the AX-12A's no-load 59 rpm), with no load, inertia or compliance.
// It exists so reads change over time, not to predict the robot.
//
// Choices this emulator makes where the e-Manual is silent (a real AX-12 may differ): a write or
// read past address 49, or a write touching a read-only or reserved byte, changes nothing and
// answers the instruction error bit; a write of a 10-bit word above 1023 (or an id above 253)
// answers the range error bit; a Goal Position outside the angle limits answers the angle limit
// error bit; in each case nothing of that packet is written.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "worker/dynamixel/bus.h"
#include "worker/dynamixel/packet.h"

namespace simloid::dynamixel {

// Control table addresses (AX-12/AX-12A; docs/reference/bioloid.md §2). Two-byte items are
// little endian; the EEPROM area is 0..23, the RAM area 24..49.
namespace ax12 {
inline constexpr uint8_t kModelNumber = 0, kFirmware = 2, kId = 3, kBaudRate = 4,
                         kReturnDelayTime = 5, kCwAngleLimit = 6, kCcwAngleLimit = 8,
                         kTemperatureLimit = 11, kMinVoltage = 12, kMaxVoltage = 13,
                         kMaxTorque = 14, kStatusReturnLevel = 16, kAlarmLed = 17, kShutdown = 18,
                         kTorqueEnable = 24, kLed = 25, kCwComplianceMargin = 26,
                         kCcwComplianceMargin = 27, kCwComplianceSlope = 28,
                         kCcwComplianceSlope = 29, kGoalPosition = 30, kMovingSpeed = 32,
                         kTorqueLimit = 34, kPresentPosition = 36, kPresentSpeed = 38,
                         kPresentLoad = 40, kPresentVoltage = 42, kPresentTemperature = 43,
                         kRegistered = 44, kMoving = 46, kLock = 47, kPunch = 48;
inline constexpr size_t kTableSize = 50;
inline constexpr uint8_t kRamStart = 24;
inline constexpr uint16_t kModelAx12 = 12;
}  // namespace ax12

class Servo {
 public:
  explicit Servo(uint8_t id);
  uint8_t id() const { return table_[ax12::kId]; }
  uint8_t byte(uint8_t address) const { return table_.at(address); }
  uint16_t word(uint8_t address) const;
  // The instruction's error byte (0: done). Either all of `bytes` is written or none.
  uint8_t Write(uint8_t address, std::span<const uint8_t> bytes);
  uint8_t Read(uint8_t address, uint8_t count, std::vector<uint8_t>& out) const;
  void Reset();  // factory defaults: id 1, as RESET does
  void Advance(double seconds);

  // REG_WRITE's pending write, applied by ACTION.
  std::optional<std::vector<uint8_t>> registered;  // address, then bytes

 private:
  void SetWord(uint8_t address, uint16_t value);
  std::array<uint8_t, ax12::kTableSize> table_{};
  double position_ = 512;  // present position with its fraction
};

class Chain {
 public:
  // IDs 1..n, one servo each (the Bioloid humanoid has 19).
  explicit Chain(int n = 19);
  explicit Chain(std::vector<uint8_t> ids);

  // Bytes from the controller in, the servos' replies out (in the order they would be sent).
  std::vector<uint8_t> Receive(std::span<const uint8_t> bytes);
  void Advance(double seconds);

  Servo* Find(uint8_t id);
  std::vector<Servo>& servos() { return servos_; }

 private:
  void Handle(const Packet& packet, std::vector<uint8_t>& out);
  void Reply(const Servo& servo, uint8_t instruction, uint8_t error,
             std::span<const uint8_t> params, std::vector<uint8_t>& out) const;

  std::vector<Servo> servos_;
  Parser parser_;
};

// A Chain behind a pseudo-terminal, served from its own thread until destroyed. Each reply
// waits the servo's Return Delay Time (2 µs a unit, 500 µs by default) before it is written.
class PtyEmulator {
 public:
  static BusResult<std::unique_ptr<PtyEmulator>> Start(Chain chain);
  ~PtyEmulator();
  PtyEmulator(const PtyEmulator&) = delete;
  PtyEmulator& operator=(const PtyEmulator&) = delete;

  const std::string& slave_path() const { return slave_path_; }

 private:
  PtyEmulator(Chain chain, int master, int slave, std::string path);
  void Serve();

  Chain chain_;
  int master_ = -1;
  int slave_ = -1;  // held open so the master never sees a hang-up between Bus sessions
  std::string slave_path_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace simloid::dynamixel
