#include "worker/dynamixel/emulator.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

namespace simloid::dynamixel {

using namespace ax12;

namespace {

// Position units a second for one Moving Speed unit: 0.111 rpm × 360°/60 s ÷ (300°/1024).
constexpr double kUnitsPerSpeedUnit = 0.111 * 6.0 * 1024.0 / 300.0;
// The AX-12A's no-load speed, 59 rpm, in position units a second.
constexpr double kMaxUnitsPerSecond = 59.0 * 6.0 * 1024.0 / 300.0;

bool ReadOnly(size_t address) {
  return address <= 2 || address == 10 || (address >= 19 && address <= 23) ||
         (address >= 36 && address <= 46);
}

// The items whose value is a 10-bit word (0..1023).
bool TenBitWord(size_t address) {
  return address == kCwAngleLimit || address == kCcwAngleLimit || address == kMaxTorque ||
         address == kGoalPosition || address == kMovingSpeed || address == kTorqueLimit ||
         address == kPunch;
}

}  // namespace

Servo::Servo(uint8_t id) {
  Reset();
  table_[kId] = id;
}

void Servo::Reset() {
  table_.fill(0);
  SetWord(kModelNumber, kModelAx12);
  table_[kFirmware] = 24;
  table_[kId] = 1;
  table_[kBaudRate] = 1;  // 2 Mbps / (1 + 1) = 1 Mbps
  table_[kReturnDelayTime] = 250;
  SetWord(kCwAngleLimit, 0);
  SetWord(kCcwAngleLimit, 1023);
  table_[kTemperatureLimit] = 70;
  table_[kMinVoltage] = 60;
  table_[kMaxVoltage] = 140;
  SetWord(kMaxTorque, 1023);
  table_[kStatusReturnLevel] = 2;
  table_[kAlarmLed] = 36;  // overheating and overload
  table_[kShutdown] = 36;
  table_[kCwComplianceMargin] = 1;
  table_[kCcwComplianceMargin] = 1;
  table_[kCwComplianceSlope] = 32;
  table_[kCcwComplianceSlope] = 32;
  position_ = 512;
  SetWord(kPresentPosition, 512);
  SetWord(kGoalPosition, 512);
  SetWord(kTorqueLimit, word(kMaxTorque));  // the RAM copy starts from the EEPROM value
  table_[kPresentVoltage] = 100;            // 10.0 V
  table_[kPresentTemperature] = 32;         // the e-Manual's READ example reads 32 °C
  SetWord(kPunch, 32);
  registered.reset();
}

uint16_t Servo::word(uint8_t address) const {
  return static_cast<uint16_t>(table_.at(address) | (table_.at(address + 1) << 8));
}

void Servo::SetWord(uint8_t address, uint16_t value) {
  table_[address] = static_cast<uint8_t>(value & 0xFF);
  table_[address + 1] = static_cast<uint8_t>(value >> 8);
}

uint8_t Servo::Read(uint8_t address, uint8_t count, std::vector<uint8_t>& out) const {
  if (count == 0 || size_t{address} + count > kTableSize) return kInstructionError;
  out.assign(table_.begin() + address, table_.begin() + address + count);
  return 0;
}

uint8_t Servo::Write(uint8_t address, std::span<const uint8_t> bytes) {
  const size_t end = size_t{address} + bytes.size();
  if (bytes.empty() || end > kTableSize) return kInstructionError;
  const bool locked = table_[kLock] != 0;
  for (size_t a = address; a < end; ++a) {
    if (ReadOnly(a) || (locked && a < kRamStart)) return kInstructionError;
  }
  // Check the packet against a copy, so a rejected write leaves the table as it was.
  std::array<uint8_t, kTableSize> next = table_;
  std::copy(bytes.begin(), bytes.end(), next.begin() + address);
  auto next_word = [&](size_t a) { return next[a] | (next[a + 1] << 8); };
  for (size_t a = 0; a + 1 < kTableSize; ++a) {
    const bool touched = a + 1 >= address && a < end;
    if (touched && TenBitWord(a) && next_word(a) > 1023) return kRangeError;
  }
  if (address <= kId && end > kId && next[kId] > 253) return kRangeError;
  const bool goal_written = address <= kGoalPosition + 1 && end > kGoalPosition;
  if (goal_written && (next_word(kGoalPosition) < next_word(kCwAngleLimit) ||
                       next_word(kGoalPosition) > next_word(kCcwAngleLimit))) {
    return kAngleLimitError;
  }
  if (next[kLock] > 1) next[kLock] = 1;  // once set, only a power cycle clears it
  if (table_[kLock] == 1) next[kLock] = 1;
  table_ = next;
  // AX-12s switch their torque on when a goal is written (as users report it; the e-Manual does
  // not say), so a goal written alone moves the emulated servo as it would the real one.
  if (goal_written) table_[kTorqueEnable] = 1;
  return 0;
}

void Servo::Advance(double seconds) {
  const double goal = word(kGoalPosition);
  const double error = goal - position_;
  double speed = 0;
  if (table_[kTorqueEnable] != 0 && error != 0 && seconds > 0) {
    const uint16_t moving_speed = word(kMovingSpeed);
    speed = moving_speed == 0 ? kMaxUnitsPerSecond
                              : std::min(kMaxUnitsPerSecond, moving_speed * kUnitsPerSpeedUnit);
    const double step = speed * seconds;
    position_ = std::abs(error) <= step ? goal : position_ + std::copysign(step, error);
  }
  SetWord(kPresentPosition, static_cast<uint16_t>(std::lround(position_)));
  const bool moving = position_ != goal && table_[kTorqueEnable] != 0;
  // Present Speed: 0..1023 counter-clockwise (position rising), +1024 clockwise.
  const auto units = static_cast<uint16_t>(moving ? std::lround(speed / kUnitsPerSpeedUnit) : 0);
  SetWord(kPresentSpeed, static_cast<uint16_t>(std::min<uint16_t>(units, 1023) |
                                               (moving && error < 0 ? 1024 : 0)));
  table_[kMoving] = moving ? 1 : 0;
}

Chain::Chain(int n) {
  for (int id = 1; id <= n; ++id) servos_.emplace_back(static_cast<uint8_t>(id));
}

Chain::Chain(std::vector<uint8_t> ids) {
  for (uint8_t id : ids) servos_.emplace_back(id);
}

Servo* Chain::Find(uint8_t id) {
  for (Servo& s : servos_) {
    if (s.id() == id) return &s;
  }
  return nullptr;
}

void Chain::Advance(double seconds) {
  for (Servo& s : servos_) s.Advance(seconds);
}

std::vector<uint8_t> Chain::Receive(std::span<const uint8_t> bytes) {
  std::vector<uint8_t> out;
  parser_.Feed(bytes);
  while (auto event = parser_.Next()) {
    if (event->ok()) {
      Handle(*event->packet, out);
    } else if (event->error == ParseError::kBadChecksum) {
      if (Servo* s = Find(event->id)) Reply(*s, 0, kChecksumError, {}, out);
    }
  }
  return out;
}

void Chain::Reply(const Servo& servo, uint8_t instruction, uint8_t error,
                  std::span<const uint8_t> params, std::vector<uint8_t>& out) const {
  const uint8_t level = servo.byte(kStatusReturnLevel);
  const bool answers = instruction == static_cast<uint8_t>(Instruction::kPing) || level >= 2 ||
                       (level == 1 && instruction == static_cast<uint8_t>(Instruction::kRead));
  if (!answers) return;
  const auto packet = EncodeStatus(servo.id(), error, params);
  out.insert(out.end(), packet.begin(), packet.end());
}

void Chain::Handle(const Packet& packet, std::vector<uint8_t>& out) {
  const auto instruction = static_cast<Instruction>(packet.code);
  const std::vector<uint8_t>& p = packet.params;
  if (instruction == Instruction::kSyncWrite) {
    if (packet.id != kBroadcastId || p.size() < 2 || p[1] == 0) return;
    const size_t per = p[1];
    if ((p.size() - 2) % (per + 1) != 0) return;
    for (size_t i = 2; i < p.size(); i += per + 1) {
      if (Servo* s = Find(p[i])) {
        (void)s->Write(p[0], std::span<const uint8_t>(p.data() + i + 1, per));
      }
    }
    return;
  }
  std::vector<Servo*> targets;
  if (packet.id == kBroadcastId) {
    for (Servo& s : servos_) targets.push_back(&s);
  } else if (Servo* s = Find(packet.id)) {
    targets.push_back(s);
  }
  for (Servo* s : targets) {
    // Nobody answers a broadcast: every servo would talk at once on the one wire.
    std::vector<uint8_t> ignored;
    std::vector<uint8_t>& reply_to = packet.id == kBroadcastId ? ignored : out;
    std::vector<uint8_t> data;
    uint8_t error = 0;
    switch (instruction) {
      case Instruction::kPing:
        if (!p.empty()) error = kInstructionError;
        break;
      case Instruction::kRead:
        error = p.size() == 2 ? s->Read(p[0], p[1], data) : kInstructionError;
        break;
      case Instruction::kWrite:
        error = p.size() >= 2 ? s->Write(p[0], std::span<const uint8_t>(p).subspan(1))
                              : kInstructionError;
        break;
      case Instruction::kRegWrite:
        if (p.size() >= 2 && size_t{p[0]} + p.size() - 1 <= kTableSize) {
          s->registered = p;
        } else {
          error = kInstructionError;
        }
        break;
      case Instruction::kAction:
        if (s->registered) {
          const std::vector<uint8_t> r = *s->registered;
          s->registered.reset();
          error = s->Write(r[0], std::span<const uint8_t>(r).subspan(1));
        } else if (packet.id != kBroadcastId) {
          error = kInstructionError;  // ACTION with nothing registered
        }
        break;
      case Instruction::kReset: {
        // The status goes out under the id the servo had when it was asked.
        Reply(*s, packet.code, 0, {}, reply_to);
        s->Reset();
        continue;
      }
      default: error = kInstructionError; break;
    }
    Reply(*s, packet.code, error, data, reply_to);
  }
}

BusResult<std::unique_ptr<PtyEmulator>> PtyEmulator::Start(Chain chain) {
  auto fail = [](const char* what) {
    return BusError{BusErrorCode::kIo, std::string(what) + ": " + std::strerror(errno)};
  };
  const int master = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0) return fail("posix_openpt");
  char name[256];
  if (grantpt(master) != 0 || unlockpt(master) != 0 || ptsname_r(master, name, sizeof name) != 0) {
    const BusError e = fail("grantpt/unlockpt/ptsname");
    ::close(master);
    return e;
  }
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  termios tio{};
  if (slave < 0 || tcgetattr(slave, &tio) != 0) {
    const BusError e = fail("open pty slave");
    if (slave >= 0) ::close(slave);
    ::close(master);
    return e;
  }
  // Raw before any Bus opens it: a cooked pty would echo and translate bytes on its own.
  cfmakeraw(&tio);
  if (tcsetattr(slave, TCSANOW, &tio) != 0 ||
      fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK) != 0) {
    const BusError e = fail("pty setup");
    ::close(slave);
    ::close(master);
    return e;
  }
  auto emulator =
      std::unique_ptr<PtyEmulator>(new PtyEmulator(std::move(chain), master, slave, name));
  emulator->thread_ = std::thread([e = emulator.get()] { e->Serve(); });
  return emulator;
}

PtyEmulator::PtyEmulator(Chain chain, int master, int slave, std::string path)
    : chain_(std::move(chain)), master_(master), slave_(slave), slave_path_(std::move(path)) {}

PtyEmulator::~PtyEmulator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  ::close(slave_);
  ::close(master_);
}

void PtyEmulator::Serve() {
  using Clock = std::chrono::steady_clock;
  auto last = Clock::now();
  uint8_t buffer[512];
  while (!stop_) {
    pollfd p{master_, POLLIN, 0};
    // The timeout bounds how long the destructor waits for this thread.
    const int ready = ::poll(&p, 1, 10);
    const auto now = Clock::now();
    chain_.Advance(std::chrono::duration<double>(now - last).count());
    last = now;
    if (ready <= 0 || !(p.revents & POLLIN)) continue;
    const ssize_t n = ::read(master_, buffer, sizeof buffer);
    if (n <= 0) continue;
    const std::vector<uint8_t> reply =
        chain_.Receive(std::span<const uint8_t>(buffer, static_cast<size_t>(n)));
    if (reply.empty()) continue;
    // A reply answers one instruction, so one servo sent it: wait that servo's delay.
    const Servo* from = chain_.Find(reply[2]);
    const uint8_t delay = from ? from->byte(kReturnDelayTime) : 0;
    std::this_thread::sleep_for(std::chrono::microseconds(2 * delay));
    size_t sent = 0;
    while (sent < reply.size() && !stop_) {
      const ssize_t w = ::write(master_, reply.data() + sent, reply.size() - sent);
      if (w > 0) {
        sent += static_cast<size_t>(w);
      } else if (errno == EAGAIN || errno == EINTR) {
        pollfd out{master_, POLLOUT, 0};
        ::poll(&out, 1, 10);
      } else {
        break;
      }
    }
  }
}

}  // namespace simloid::dynamixel
