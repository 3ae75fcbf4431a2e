#include "worker/dynamixel/emulator.h"

#include <gtest/gtest.h>

#include <vector>

#include "tests/dynamixel/examples.h"

namespace simloid::dynamixel {
namespace {

using Bytes = std::vector<uint8_t>;
using namespace ax12;

TEST(Ax12Emulator, AnswersThePingExampleByteForByte) {
  Chain chain;
  EXPECT_EQ(chain.Receive(examples::kPing), examples::kPingStatus);
}

TEST(Ax12Emulator, AnswersTheTemperatureReadExampleByteForByte) {
  Chain chain;
  EXPECT_EQ(chain.Receive(examples::kReadTemperature), examples::kReadTemperatureStatus);
}

TEST(Ax12Emulator, TheWriteIdExampleRenamesServoOne) {
  Chain chain;
  // The status comes from the servo's new id: the write is done before the reply.
  EXPECT_EQ(chain.Receive(examples::kWriteId), EncodeStatus(0, 0));
  EXPECT_EQ(chain.Find(1), nullptr);
  ASSERT_NE(chain.Find(0), nullptr);
  EXPECT_EQ(chain.Receive(EncodeInstruction(0, Instruction::kPing)), EncodeStatus(0, 0));
}

TEST(Ax12Emulator, TheSyncWriteExampleSetsGoalAndSpeedWithoutAReply) {
  Chain chain(Bytes{0, 1, 2, 3});
  EXPECT_TRUE(chain.Receive(examples::kSyncWrite).empty());
  const uint16_t goal[] = {0x010, 0x220, 0x030, 0x220};
  const uint16_t speed[] = {0x150, 0x360, 0x170, 0x380};
  for (uint8_t id = 0; id < 4; ++id) {
    const Servo* s = chain.Find(id);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->word(kGoalPosition), goal[id]) << "id " << int{id};
    EXPECT_EQ(s->word(kMovingSpeed), speed[id]) << "id " << int{id};
  }
}

TEST(Ax12Emulator, HasTheAx12Defaults) {
  Chain chain;
  const Bytes reply = chain.Receive(EncodeInstruction(7, Instruction::kRead, Bytes{0, 50}));
  const auto events = ParseAll(reply);
  ASSERT_EQ(events.size(), 1u);
  ASSERT_TRUE(events[0].ok());
  const Bytes& t = events[0].packet->params;
  ASSERT_EQ(t.size(), 50u);
  EXPECT_EQ(t[0] | t[1] << 8, 12);  // model number
  EXPECT_EQ(t[kId], 7);
  EXPECT_EQ(t[kReturnDelayTime], 250);
  EXPECT_EQ(t[kCcwAngleLimit] | t[kCcwAngleLimit + 1] << 8, 1023);
  EXPECT_EQ(t[kMaxTorque] | t[kMaxTorque + 1] << 8, 1023);
  EXPECT_EQ(t[kStatusReturnLevel], 2);
  EXPECT_EQ(t[kCwComplianceMargin], 1);
  EXPECT_EQ(t[kCcwComplianceSlope], 32);
  EXPECT_EQ(t[kTorqueLimit] | t[kTorqueLimit + 1] << 8, 1023);
  EXPECT_EQ(t[kPunch] | t[kPunch + 1] << 8, 32);
}

TEST(Ax12Emulator, RefusesWritesToReadOnlyBytesWithTheInstructionError) {
  Chain chain;
  const Bytes reply =
      chain.Receive(EncodeInstruction(2, Instruction::kWrite, Bytes{kPresentPosition, 0, 1}));
  EXPECT_EQ(reply, EncodeStatus(2, kInstructionError));
  EXPECT_EQ(chain.Find(2)->word(kPresentPosition), 512);
  // Past the table's end, too.
  EXPECT_EQ(chain.Receive(EncodeInstruction(2, Instruction::kRead, Bytes{49, 2})),
            EncodeStatus(2, kInstructionError));
}

TEST(Ax12Emulator, RefusesOutOfRangeWordsAndGoalsBeyondTheAngleLimits) {
  Chain chain;
  EXPECT_EQ(chain.Receive(EncodeInstruction(3, Instruction::kWrite, Bytes{kMovingSpeed, 0, 4})),
            EncodeStatus(3, kRangeError));
  EXPECT_EQ(chain.Find(3)->word(kMovingSpeed), 0);
  EXPECT_EQ(chain.Receive(EncodeInstruction(3, Instruction::kWrite, Bytes{kCwAngleLimit, 100, 0})),
            EncodeStatus(3, 0));
  EXPECT_EQ(chain.Receive(EncodeInstruction(3, Instruction::kWrite, Bytes{kGoalPosition, 50, 0})),
            EncodeStatus(3, kAngleLimitError));
  EXPECT_EQ(chain.Find(3)->word(kGoalPosition), 512);
}

TEST(Ax12Emulator, AnswersABadChecksumWithTheChecksumBit) {
  Chain chain;
  Bytes bad = examples::kPing;
  bad.back() ^= 0x55;
  EXPECT_EQ(chain.Receive(bad), EncodeStatus(1, kChecksumError));
}

TEST(Ax12Emulator, AnswersAsTheStatusReturnLevelSays) {
  Chain chain;
  // The reply follows the table as the write left it (as the WRITE ID example answers from the
  // new id): level 1 already keeps this WRITE's status back.
  EXPECT_TRUE(chain.Receive(EncodeInstruction(4, Instruction::kWrite, Bytes{kStatusReturnLevel, 1}))
                  .empty());
  // Level 1: READ and PING answer, WRITE does not.
  EXPECT_TRUE(chain.Receive(EncodeInstruction(4, Instruction::kWrite, Bytes{kLed, 1})).empty());
  EXPECT_EQ(chain.Receive(EncodeInstruction(4, Instruction::kRead, Bytes{kLed, 1})),
            EncodeStatus(4, 0, Bytes{1}));
  EXPECT_TRUE(chain.Receive(EncodeInstruction(4, Instruction::kWrite, Bytes{kStatusReturnLevel, 0}))
                  .empty());
  EXPECT_TRUE(chain.Receive(EncodeInstruction(4, Instruction::kRead, Bytes{kLed, 1})).empty());
  EXPECT_EQ(chain.Receive(EncodeInstruction(4, Instruction::kPing)), EncodeStatus(4, 0));
}

TEST(Ax12Emulator, NobodyAnswersABroadcast) {
  Chain chain;
  EXPECT_TRUE(chain.Receive(EncodeInstruction(kBroadcastId, Instruction::kPing)).empty());
  EXPECT_TRUE(
      chain.Receive(EncodeInstruction(kBroadcastId, Instruction::kWrite, Bytes{kLed, 1})).empty());
  for (const Servo& s : chain.servos()) EXPECT_EQ(s.byte(kLed), 1);
}

TEST(Ax12Emulator, RegWriteWaitsForAction) {
  Chain chain;
  EXPECT_EQ(chain.Receive(EncodeInstruction(5, Instruction::kRegWrite, Bytes{kGoalPosition, 0, 2})),
            EncodeStatus(5, 0));
  EXPECT_EQ(chain.Find(5)->word(kGoalPosition), 512);
  EXPECT_TRUE(chain.Receive(EncodeInstruction(kBroadcastId, Instruction::kAction)).empty());
  EXPECT_EQ(chain.Find(5)->word(kGoalPosition), 0x200);
  EXPECT_EQ(chain.Receive(EncodeInstruction(5, Instruction::kAction)),
            EncodeStatus(5, kInstructionError));
}

TEST(Ax12Emulator, AnUnknownInstructionAnswersTheInstructionError) {
  Chain chain;
  EXPECT_EQ(chain.Receive(EncodeInstruction(6, static_cast<Instruction>(0x42))),
            EncodeStatus(6, kInstructionError));
}

TEST(Ax12Emulator, ResetRestoresDefaultsAndIdOne) {
  Chain chain(Bytes{9});
  EXPECT_EQ(chain.Receive(EncodeInstruction(9, Instruction::kWrite, Bytes{kLed, 1})),
            EncodeStatus(9, 0));
  EXPECT_EQ(chain.Receive(EncodeInstruction(9, Instruction::kReset)), EncodeStatus(9, 0));
  ASSERT_NE(chain.Find(1), nullptr);
  EXPECT_EQ(chain.Find(1)->byte(kLed), 0);
}

TEST(Ax12Emulator, PresentPositionSlewsTowardTheGoalAtMovingSpeed) {
  Chain chain(Bytes{1});
  // Speed 100 units = 11.1 rpm = 227 position units a second.
  EXPECT_EQ(chain.Receive(EncodeInstruction(1, Instruction::kWrite,
                                            Bytes{kGoalPosition, 0x00, 0x03, 100, 0})),
            EncodeStatus(1, 0));
  const Servo& s = *chain.Find(1);
  EXPECT_EQ(s.byte(kTorqueEnable), 1);  // a goal switches the torque on
  chain.Advance(0.5);
  EXPECT_NEAR(s.word(kPresentPosition), 512 + 113.7, 1.0);
  EXPECT_EQ(s.byte(kMoving), 1);
  EXPECT_EQ(s.word(kPresentSpeed), 100);
  chain.Advance(5.0);
  EXPECT_EQ(s.word(kPresentPosition), 0x300);
  EXPECT_EQ(s.byte(kMoving), 0);
  EXPECT_EQ(s.word(kPresentSpeed), 0);
}

TEST(Ax12Emulator, DoesNotMoveWithTheTorqueOff) {
  Chain chain(Bytes{1});
  Servo& s = *chain.Find(1);
  ASSERT_EQ(s.Write(kGoalPosition, Bytes{0, 1}), 0);
  ASSERT_EQ(s.Write(kTorqueEnable, Bytes{0}), 0);
  chain.Advance(1.0);
  EXPECT_EQ(s.word(kPresentPosition), 512);
}

}  // namespace
}  // namespace simloid::dynamixel
