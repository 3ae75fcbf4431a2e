// The Bus against the emulator over a real pseudo-terminal, and against a pty nobody answers.
#include "worker/dynamixel/bus.h"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>
#include <vector>

#include "worker/dynamixel/emulator.h"

namespace simloid::dynamixel {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<uint8_t>;

std::unique_ptr<PtyEmulator> StartEmulator(Chain chain = Chain()) {
  auto started = PtyEmulator::Start(std::move(chain));
  EXPECT_TRUE(started.ok()) << (started.ok() ? "" : started.error().message());
  return started.ok() ? std::move(started.value()) : nullptr;
}

Bus OpenBus(const std::string& path, BusOptions options = {}) {
  auto bus = Bus::Open(path, options);
  if (!bus.ok()) {
    ADD_FAILURE() << bus.error().message();
    std::abort();
  }
  return std::move(bus.value());
}

TEST(DynamixelBus, PingsAllNineteenServos) {
  auto emulator = StartEmulator();
  ASSERT_NE(emulator, nullptr);
  Bus bus = OpenBus(emulator->slave_path());
  EXPECT_EQ(bus.actual_baud(), 1'000'000);
  for (uint8_t id = 1; id <= 19; ++id) {
    auto ping = bus.Ping(id);
    EXPECT_TRUE(ping.ok()) << "id " << int{id} << ": " << (ping.ok() ? "" : ping.error().message());
  }
  // Id 20 is not on the chain: a named timeout, not a hang.
  auto missing = bus.Ping(20);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, BusErrorCode::kTimeout);
}

TEST(DynamixelBus, ReadsAndWritesARegister) {
  auto emulator = StartEmulator();
  ASSERT_NE(emulator, nullptr);
  Bus bus = OpenBus(emulator->slave_path());
  auto model = bus.Read16(3, ax12::kModelNumber);
  ASSERT_TRUE(model.ok()) << model.error().message();
  EXPECT_EQ(model.value(), 12);
  ASSERT_TRUE(bus.Write16(3, ax12::kTorqueLimit, 600).ok());
  auto limit = bus.Read16(3, ax12::kTorqueLimit);
  ASSERT_TRUE(limit.ok()) << limit.error().message();
  EXPECT_EQ(limit.value(), 600);
  auto other = bus.Read16(4, ax12::kTorqueLimit);
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other.value(), 1023);
}

TEST(DynamixelBus, AServoErrorIsNamed) {
  auto emulator = StartEmulator();
  ASSERT_NE(emulator, nullptr);
  Bus bus = OpenBus(emulator->slave_path());
  const auto refused = bus.Write16(5, ax12::kPresentPosition, 100);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, BusErrorCode::kServoError);
  EXPECT_EQ(refused.error().servo_error, kInstructionError);
  EXPECT_NE(refused.error().detail.find("instruction"), std::string::npos);
}

TEST(DynamixelBus, SyncWrittenGoalsAreApproachedOverTime) {
  auto emulator = StartEmulator();
  ASSERT_NE(emulator, nullptr);
  Bus bus = OpenBus(emulator->slave_path());
  std::vector<SyncWriteEntry> entries;
  // Goals 512 ± 100 alternating, at speed 50 (about 113 units a second): about 0.88 s to arrive,
  // so a loaded machine (CI runs two tests at a time) has 0.7 s of slack before the early reads
  // see them arrived.
  for (uint8_t id = 1; id <= 19; ++id) {
    const uint16_t goal = id % 2 ? 612 : 412;
    entries.push_back(
        {id, {static_cast<uint8_t>(goal & 0xFF), static_cast<uint8_t>(goal >> 8), 50, 0}});
  }
  ASSERT_TRUE(bus.SyncWrite(ax12::kGoalPosition, entries).ok());
  std::this_thread::sleep_for(150ms);
  std::vector<int> early(20);
  for (uint8_t id = 1; id <= 19; ++id) {
    auto p = bus.Read16(id, ax12::kPresentPosition);
    ASSERT_TRUE(p.ok()) << p.error().message();
    early[id] = p.value();
    const int goal = id % 2 ? 612 : 412;
    // On the way: moved from 512, not yet there.
    EXPECT_GT(std::abs(early[id] - 512), 5) << "id " << int{id};
    EXPECT_LT(std::abs(early[id] - 512), 100) << "id " << int{id};
    EXPECT_LT(std::abs(goal - early[id]), 100) << "id " << int{id};
  }
  std::this_thread::sleep_for(1000ms);
  for (uint8_t id = 1; id <= 19; ++id) {
    auto p = bus.Read16(id, ax12::kPresentPosition);
    ASSERT_TRUE(p.ok()) << p.error().message();
    EXPECT_EQ(p.value(), id % 2 ? 612 : 412) << "id " << int{id};
    auto moving = bus.Read(id, ax12::kMoving, 1);
    ASSERT_TRUE(moving.ok());
    EXPECT_EQ(moving.value(), Bytes{0});
  }
}

TEST(DynamixelBus, OpensANonStandardRateThroughBother) {
  auto emulator = StartEmulator();
  ASSERT_NE(emulator, nullptr);
  BusOptions options;
  options.baud = 250'000;  // AX-12 Baud Rate 7; glibc has no B250000
  Bus bus = OpenBus(emulator->slave_path(), options);
  EXPECT_EQ(bus.actual_baud(), 250'000);
  EXPECT_TRUE(bus.Ping(1).ok());
  options.baud = 2'000'000;
  auto too_fast = Bus::Open(emulator->slave_path(), options);
  ASSERT_FALSE(too_fast.ok());
  EXPECT_EQ(too_fast.error().code, BusErrorCode::kBadArgument);
}

// A pty with no emulator behind it: the test itself plays (or withholds) the servo.
int OpenPtyMaster() {
  const int fd = posix_openpt(O_RDWR | O_NOCTTY);
  if (fd < 0) return -1;
  if (grantpt(fd) != 0 || unlockpt(fd) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string PtySlavePath(int master) {
  char name[256];
  return ptsname_r(master, name, sizeof name) == 0 ? std::string(name) : std::string();
}

TEST(DynamixelBus, TimesOutOnAPtyNobodyAnswers) {
  const int master = OpenPtyMaster();
  ASSERT_GE(master, 0);
  const std::string name = PtySlavePath(master);
  ASSERT_FALSE(name.empty());
  BusOptions options;
  options.reply_timeout = 100ms;
  {
    Bus bus = OpenBus(name, options);
    const auto start = std::chrono::steady_clock::now();
    auto ping = bus.Ping(1);
    auto read = bus.Read(1, ax12::kPresentPosition, 2);
    const auto took = std::chrono::steady_clock::now() - start;
    ASSERT_FALSE(ping.ok());
    EXPECT_EQ(ping.error().code, BusErrorCode::kTimeout);
    ASSERT_FALSE(read.ok());
    EXPECT_EQ(read.error().code, BusErrorCode::kTimeout);
    EXPECT_GE(took, 200ms);
    EXPECT_LT(took, 600ms);
    // The ping did go out, byte for byte.
    uint8_t sent[6] = {};
    ASSERT_EQ(::read(master, sent, sizeof sent), 6);
    EXPECT_EQ(Bytes(sent, sent + 6), EncodeInstruction(1, Instruction::kPing));
  }
  ::close(master);
}

TEST(DynamixelBus, ACorruptOrHalfReplyIsNamed) {
  const int master = OpenPtyMaster();
  ASSERT_GE(master, 0);
  const std::string name = PtySlavePath(master);
  ASSERT_FALSE(name.empty());
  BusOptions options;
  options.reply_timeout = 100ms;
  Bus bus = OpenBus(name, options);
  // Answer from a thread the moment the instruction arrives; the Bus flushes its input first.
  auto answer = [&](Bytes reply) {
    return std::thread([master, reply] {
      uint8_t in[16];
      if (::read(master, in, sizeof in) > 0) {
        if (::write(master, reply.data(), reply.size()) < 0) std::abort();
      }
    });
  };
  struct Case {
    Bytes reply;
    BusErrorCode code;
  };
  Bytes corrupt = EncodeStatus(1, 0);
  corrupt.back() ^= 1;
  const Bytes whole = EncodeStatus(1, 0);
  const std::vector<Case> cases = {
      {corrupt, BusErrorCode::kBadChecksum},
      {Bytes(whole.begin(), whole.end() - 1), BusErrorCode::kTruncated},
      {EncodeStatus(2, 0), BusErrorCode::kWrongId},
      {EncodeStatus(1, 0, Bytes{7}), BusErrorCode::kLengthMismatch},
      {EncodeStatus(1, kOverheatingError), BusErrorCode::kServoError},
  };
  for (const Case& c : cases) {
    std::thread t = answer(c.reply);
    auto ping = bus.Ping(1);
    t.join();
    ASSERT_FALSE(ping.ok());
    EXPECT_EQ(ping.error().code, c.code) << ping.error().message();
  }
  // And with noise before a good reply, the reply is found.
  Bytes noisy = {0x00, 0xFF, 0x37};
  noisy.insert(noisy.end(), whole.begin(), whole.end());
  std::thread t = answer(noisy);
  auto ping = bus.Ping(1);
  t.join();
  EXPECT_TRUE(ping.ok()) << ping.error().message();
  ::close(master);
}

}  // namespace
}  // namespace simloid::dynamixel
