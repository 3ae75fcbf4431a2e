#include "worker/dynamixel/bus.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "worker/dynamixel/serial_speed.h"

namespace simloid::dynamixel {

const char* BusErrorName(BusErrorCode code) {
  switch (code) {
    case BusErrorCode::kIo: return "io";
    case BusErrorCode::kTimeout: return "timeout";
    case BusErrorCode::kBadChecksum: return "bad checksum";
    case BusErrorCode::kBadLength: return "bad length";
    case BusErrorCode::kTruncated: return "truncated";
    case BusErrorCode::kWrongId: return "wrong id";
    case BusErrorCode::kLengthMismatch: return "length mismatch";
    case BusErrorCode::kServoError: return "servo error";
    case BusErrorCode::kBadArgument: return "bad argument";
  }
  return "?";
}

std::string BusError::message() const { return std::string(BusErrorName(code)) + ": " + detail; }

namespace {

BusError Errno(const std::string& what) {
  return BusError{BusErrorCode::kIo, what + ": " + std::strerror(errno)};
}

struct StandardRate {
  int baud;
  speed_t constant;
};
constexpr std::array kStandardRates = {
    StandardRate{9600, B9600},     StandardRate{19200, B19200},     StandardRate{38400, B38400},
    StandardRate{57600, B57600},   StandardRate{115200, B115200},   StandardRate{230400, B230400},
    StandardRate{460800, B460800}, StandardRate{500000, B500000},   StandardRate{576000, B576000},
    StandardRate{921600, B921600}, StandardRate{1000000, B1000000},
};

const StandardRate& ClosestStandard(int baud) {
  const StandardRate* best = &kStandardRates.front();
  for (const StandardRate& r : kStandardRates) {
    if (std::abs(r.baud - baud) < std::abs(best->baud - baud)) best = &r;
  }
  return *best;
}

}  // namespace

BusResult<Bus> Bus::Open(const std::string& path, BusOptions options) {
  if (options.baud <= 0 || options.baud > 1'000'000) {
    return BusError{BusErrorCode::kBadArgument,
                    "baud " + std::to_string(options.baud) + " (1 to 1000000: the AX-12's range)"};
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Errno("open " + path);
  Bus bus(fd, options, 0);
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) return Errno("tcgetattr " + path);
  // Raw: no echo, no line editing, no CR/LF translation, no XON/XOFF (0x11 and 0x13 are data).
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  const StandardRate& closest = ClosestStandard(options.baud);
  cfsetispeed(&tio, closest.constant);
  cfsetospeed(&tio, closest.constant);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) return Errno("tcsetattr " + path);
  bus.actual_baud_ = closest.baud;
  if (closest.baud != options.baud && SetCustomBaud(fd, options.baud)) {
    bus.actual_baud_ = options.baud;
  }
  return bus;
}

Bus::Bus(int fd, BusOptions options, int actual_baud)
    : fd_(fd), options_(options), actual_baud_(actual_baud) {}

Bus::Bus(Bus&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      options_(other.options_),
      actual_baud_(other.actual_baud_) {}

Bus& Bus::operator=(Bus&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    options_ = other.options_;
    actual_baud_ = other.actual_baud_;
  }
  return *this;
}

Bus::~Bus() {
  if (fd_ >= 0) ::close(fd_);
}

BusResult<Done> Bus::Send(const std::vector<uint8_t>& packet) {
  // A late reply to an earlier call must not be read as the answer to this one.
  tcflush(fd_, TCIFLUSH);
  size_t sent = 0;
  const auto deadline = std::chrono::steady_clock::now() + options_.reply_timeout;
  while (sent < packet.size()) {
    const ssize_t n = ::write(fd_, packet.data() + sent, packet.size() - sent);
    if (n > 0) {
      sent += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) return Errno("write");
    const auto left =
        std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return BusError{BusErrorCode::kTimeout, "the port took no bytes"};
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left.count()));
  }
  return Done{};
}

BusResult<Packet> Bus::Receive(uint8_t id, size_t param_count) {
  Parser parser;
  const auto deadline = std::chrono::steady_clock::now() + options_.reply_timeout;
  std::array<uint8_t, 256> chunk{};
  while (true) {
    while (auto event = parser.Next()) {
      if (event->ok()) {
        const Packet& p = *event->packet;
        if (p.id != id) {
          return BusError{BusErrorCode::kWrongId, "asked id " + std::to_string(id) +
                                                      ", reply from id " + std::to_string(p.id)};
        }
        if (p.params.size() != param_count) {
          return BusError{BusErrorCode::kLengthMismatch,
                          "id " + std::to_string(id) + ": expected " + std::to_string(param_count) +
                              " params, got " + std::to_string(p.params.size())};
        }
        if (p.code != 0) {
          return BusError{BusErrorCode::kServoError,
                          "id " + std::to_string(id) + ": " + ErrorBitNames(p.code), p.code};
        }
        return *event->packet;
      }
      switch (event->error) {
        case ParseError::kNoiseSkipped: break;  // line noise before the reply is harmless
        case ParseError::kBadChecksum:
          return BusError{BusErrorCode::kBadChecksum, "reply from id " + std::to_string(event->id)};
        case ParseError::kBadLength:
          return BusError{BusErrorCode::kBadLength, "reply from id " + std::to_string(event->id)};
        case ParseError::kTruncated: break;  // Next() never says it
      }
    }
    const auto left =
        std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      const std::string what = "no reply from id " + std::to_string(id) + " within " +
                               std::to_string(options_.reply_timeout.count()) + " ms";
      if (parser.buffered() > 0) {
        return BusError{BusErrorCode::kTruncated,
                        what + " (" + std::to_string(parser.buffered()) + " bytes of a reply)"};
      }
      return BusError{BusErrorCode::kTimeout, what};
    }
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno != EINTR) return Errno("poll");
    if (ready <= 0) continue;
    const ssize_t n = ::read(fd_, chunk.data(), chunk.size());
    if (n > 0) {
      parser.Feed(std::span<const uint8_t>(chunk.data(), static_cast<size_t>(n)));
    } else if (n < 0 && errno != EAGAIN && errno != EINTR) {
      return Errno("read");
    } else if (n == 0 || (p.revents & POLLHUP)) {
      // A hung-up pty polls readable for ever: wait out the timeout instead of spinning.
      ::poll(nullptr, 0, static_cast<int>(left.count()));
    }
  }
}

BusResult<Packet> Bus::Transact(const std::vector<uint8_t>& packet, uint8_t id,
                                size_t param_count) {
  if (id == kBroadcastId) {
    return BusError{BusErrorCode::kBadArgument, "broadcast id: no servo replies to it"};
  }
  if (auto sent = Send(packet); !sent) return sent.error();
  return Receive(id, param_count);
}

BusResult<Done> Bus::Ping(uint8_t id) {
  auto reply = Transact(EncodeInstruction(id, Instruction::kPing), id, 0);
  if (!reply) return reply.error();
  return Done{};
}

BusResult<std::vector<uint8_t>> Bus::Read(uint8_t id, uint8_t address, uint8_t count) {
  if (count == 0) return BusError{BusErrorCode::kBadArgument, "read of 0 bytes"};
  const std::array<uint8_t, 2> params{address, count};
  if (options_.status_return_level == 0) {
    return BusError{BusErrorCode::kBadArgument, "status return level 0: servos answer no READ"};
  }
  auto reply = Transact(EncodeInstruction(id, Instruction::kRead, params), id, count);
  if (!reply) return reply.error();
  return std::move(reply.value().params);
}

BusResult<uint16_t> Bus::Read16(uint8_t id, uint8_t address) {
  auto bytes = Read(id, address, 2);
  if (!bytes) return bytes.error();
  return static_cast<uint16_t>(bytes.value()[0] | (bytes.value()[1] << 8));
}

BusResult<Done> Bus::Write(uint8_t id, uint8_t address, std::span<const uint8_t> bytes) {
  if (bytes.empty() || bytes.size() > 252) {
    return BusError{BusErrorCode::kBadArgument,
                    "write of " + std::to_string(bytes.size()) + " bytes (1 to 252 fit a packet)"};
  }
  std::vector<uint8_t> params{address};
  params.insert(params.end(), bytes.begin(), bytes.end());
  const auto packet = EncodeInstruction(id, Instruction::kWrite, params);
  if (id == kBroadcastId || options_.status_return_level < 2) return Send(packet);
  auto reply = Transact(packet, id, 0);
  if (!reply) return reply.error();
  return Done{};
}

BusResult<Done> Bus::Write16(uint8_t id, uint8_t address, uint16_t value) {
  const std::array<uint8_t, 2> bytes{static_cast<uint8_t>(value & 0xFF),
                                     static_cast<uint8_t>(value >> 8)};
  return Write(id, address, bytes);
}

BusResult<Done> Bus::SyncWrite(uint8_t address, std::span<const SyncWriteEntry> entries) {
  if (entries.empty()) return BusError{BusErrorCode::kBadArgument, "sync write to no servo"};
  const size_t per = entries.front().data.size();
  if (per == 0 || entries.size() * (per + 1) + 2 > 253) {
    return BusError{BusErrorCode::kBadArgument, "sync write does not fit one packet"};
  }
  for (const SyncWriteEntry& e : entries) {
    if (e.data.size() != per) {
      return BusError{BusErrorCode::kBadArgument, "sync write: every servo's data has one size"};
    }
  }
  return Send(EncodeSyncWrite(address, entries));
}

}  // namespace simloid::dynamixel
