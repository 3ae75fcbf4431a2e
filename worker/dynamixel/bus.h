#pragma once
// A Dynamixel protocol 1.0 bus over a serial port: a USB2Dynamixel or U2D2 (FTDI) at 1 Mbps, a
// CM-5/CM-510 in toss mode at 57.6 kbps, or the emulator's pseudo-terminal (emulator.h).
// docs/real-robot.md has the wiring.
//
// FTDI adapters hold received bytes for up to their latency timer, 16 ms by default, before
// sending them up the USB: every reply then costs 16 ms, and a 19-servo read round takes 300 ms.
// Set it to 1 ms (as root, per adapter):
//   echo 1 > /sys/bus/usb-serial/devices/ttyUSB0/latency_timer
// The default reply timeout is longer than 16 ms so that an untuned adapter is slow, not broken.
//
// Every call waits at most its timeout: a missing, late or corrupt reply is a named BusError.
#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "worker/dynamixel/packet.h"

namespace simloid::dynamixel {

enum class BusErrorCode {
  kIo,              // open, termios or write failed (errno in the detail)
  kTimeout,         // no complete reply within the timeout
  kBadChecksum,     // a reply arrived with a wrong checksum
  kBadLength,       // a reply's LENGTH < 2
  kTruncated,       // the timeout ended inside a reply
  kWrongId,         // a good reply from another servo than the one asked
  kLengthMismatch,  // a good reply with another number of params than the instruction implies
  kServoError,      // the reply's error byte is not 0 (servo_error holds it, named in the detail)
  kBadArgument,     // the call asked for what protocol 1.0 cannot say
};
const char* BusErrorName(BusErrorCode code);

struct BusError {
  BusErrorCode code = BusErrorCode::kIo;
  std::string detail;
  uint8_t servo_error = 0;
  std::string message() const;  // "timeout: ..."
};

// A value or a BusError. REQUIRES: ok() before value(), !ok() before error().
template <typename T>
class [[nodiscard]] BusResult {
 public:
  BusResult(T value) : data_(std::move(value)) {}         // NOLINT: implicit by design
  BusResult(BusError error) : data_(std::move(error)) {}  // NOLINT
  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(data_); }
  const T& value() const& { return std::get<0>(data_); }
  T&& value() && { return std::get<0>(std::move(data_)); }
  const BusError& error() const { return std::get<1>(data_); }

 private:
  std::variant<T, BusError> data_;
};
struct Done {};  // what a call that returns nothing but success returns

struct BusOptions {
  int baud = 1'000'000;
  std::chrono::milliseconds reply_timeout{50};
  // What the servos' Status Return Level (address 16) is set to: 2 answers everything, 1 only
  // READ (and PING), 0 only PING. The bus must know, or it waits out a timeout for a reply that
  // never comes.
  int status_return_level = 2;
};

class Bus {
 public:
  // Opens `path` in raw 8N1 at options.baud: a standard rate exactly, another through
  // termios2/BOTHER where Linux has it, else the closest standard rate (actual_baud() says).
  static BusResult<Bus> Open(const std::string& path, BusOptions options = {});
  Bus(Bus&& other) noexcept;
  Bus& operator=(Bus&& other) noexcept;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;
  ~Bus();

  int actual_baud() const { return actual_baud_; }

  BusResult<Done> Ping(uint8_t id);
  // Exactly `count` bytes (count 0 is a bad argument).
  BusResult<std::vector<uint8_t>> Read(uint8_t id, uint8_t address, uint8_t count);
  BusResult<uint16_t> Read16(uint8_t id, uint8_t address);  // little endian, as the AX-12
  BusResult<Done> Write(uint8_t id, uint8_t address, std::span<const uint8_t> bytes);
  BusResult<Done> Write16(uint8_t id, uint8_t address, uint16_t value);
  // One broadcast packet, no reply: the way to move all servos in the same instant.
  BusResult<Done> SyncWrite(uint8_t address, std::span<const SyncWriteEntry> entries);

 private:
  Bus(int fd, BusOptions options, int actual_baud);
  BusResult<Done> Send(const std::vector<uint8_t>& packet);
  // Sends and waits for the status of `id` with `param_count` params.
  BusResult<Packet> Transact(const std::vector<uint8_t>& packet, uint8_t id, size_t param_count);
  BusResult<Packet> Receive(uint8_t id, size_t param_count);

  int fd_ = -1;
  BusOptions options_;
  int actual_baud_ = 0;
};

}  // namespace simloid::dynamixel
