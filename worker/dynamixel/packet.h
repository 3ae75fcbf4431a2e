#pragma once
// Dynamixel protocol 1.0 packets, as the AX-12 speaks them (docs/reference/bioloid.md §2,
// docs/real-robot.md). Pure bytes in, bytes out: the serial port lives in bus.h, so the same
// encoder and parser serve the Bus, the emulator and the tests.
//   instruction: FF FF ID LENGTH INSTRUCTION PARAM... CHECKSUM
//   status:      FF FF ID LENGTH ERROR PARAM... CHECKSUM
// LENGTH = number of params + 2; CHECKSUM = ~(ID + LENGTH + INSTRUCTION/ERROR + params) & 0xFF.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace simloid::dynamixel {

inline constexpr uint8_t kBroadcastId = 0xFE;

enum class Instruction : uint8_t {
  kPing = 0x01,
  kRead = 0x02,
  kWrite = 0x03,
  kRegWrite = 0x04,
  kAction = 0x05,
  kReset = 0x06,
  kSyncWrite = 0x83,
};

// The status packet's error byte, one bit per cause (bit 7 is unused on the AX-12).
inline constexpr uint8_t kInputVoltageError = 1 << 0;
inline constexpr uint8_t kAngleLimitError = 1 << 1;
inline constexpr uint8_t kOverheatingError = 1 << 2;
inline constexpr uint8_t kRangeError = 1 << 3;
inline constexpr uint8_t kChecksumError = 1 << 4;
inline constexpr uint8_t kOverloadError = 1 << 5;
inline constexpr uint8_t kInstructionError = 1 << 6;

// "angle limit, overload" for 0x22; "none" for 0. Bit 7 reads "bit 7".
std::string ErrorBitNames(uint8_t error);

// One decoded packet: `code` is the instruction of an instruction packet, the error byte of a
// status packet (the framing is the same, so the parser does not know which it reads).
struct Packet {
  uint8_t id = 0;
  uint8_t code = 0;
  std::vector<uint8_t> params;
  bool operator==(const Packet&) const = default;
};

uint8_t Checksum(uint8_t id, uint8_t length, uint8_t code, std::span<const uint8_t> params);

// REQUIRES: params.size() <= 253 (LENGTH is one byte).
std::vector<uint8_t> EncodeInstruction(uint8_t id, Instruction instruction,
                                       std::span<const uint8_t> params = {});
std::vector<uint8_t> EncodeStatus(uint8_t id, uint8_t error, std::span<const uint8_t> params = {});

// SYNC_WRITE's params: start address, bytes per servo, then each servo's id and its bytes.
struct SyncWriteEntry {
  uint8_t id = 0;
  std::vector<uint8_t> data;
};
// REQUIRES: every entry's data has the same, non-zero size; the packet fits LENGTH.
std::vector<uint8_t> EncodeSyncWrite(uint8_t address, std::span<const SyncWriteEntry> entries);

enum class ParseError {
  kBadChecksum,   // a whole frame whose checksum is wrong
  kBadLength,     // LENGTH < 2: no frame can have fewer than the code and the checksum
  kTruncated,     // the stream ended inside a frame
  kNoiseSkipped,  // bytes before a header, dropped
};
const char* ParseErrorName(ParseError error);

struct ParseEvent {
  std::optional<Packet> packet;                 // set when a good frame was read
  ParseError error = ParseError::kBadChecksum;  // meaningful only without a packet
  uint8_t id = 0;      // the frame's id, also for kBadChecksum (a servo answers those)
  size_t skipped = 0;  // kNoiseSkipped: how many bytes
  bool ok() const { return packet.has_value(); }
};

// A streaming parser: feed it what the port returns, in any pieces, and take events out. It
// resyncs on garbage by dropping one byte and searching for the next FF FF: a checksum failure
// may be a false header inside noise, and the real frame may start one byte later.
class Parser {
 public:
  void Feed(std::span<const uint8_t> bytes);
  // The next event, or nothing while the buffer holds no complete frame or noise.
  std::optional<ParseEvent> Next();
  // End of stream: a half frame left over is kTruncated (and is dropped).
  std::optional<ParseEvent> Finish();
  size_t buffered() const { return buffer_.size(); }
  void Clear() { buffer_.clear(); }

 private:
  std::vector<uint8_t> buffer_;
};

// Every event in `bytes`, Finish() included: for tests and one-shot decoding.
std::vector<ParseEvent> ParseAll(std::span<const uint8_t> bytes);

}  // namespace simloid::dynamixel
