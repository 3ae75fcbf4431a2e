#include "worker/dynamixel/packet.h"

#include <gtest/gtest.h>

#include <vector>

#include "tests/dynamixel/examples.h"

namespace simloid::dynamixel {
namespace {

using Bytes = std::vector<uint8_t>;

// The checksum over the frame's body, from the definition (not through Checksum()).
uint8_t SumByHand(const Bytes& frame) {
  unsigned sum = 0;
  for (size_t i = 2; i + 1 < frame.size(); ++i) sum += frame[i];
  return static_cast<uint8_t>(~sum);
}

TEST(DynamixelPacket, ExampleChecksumsHoldByDefinition) {
  for (const Bytes& frame :
       {examples::kPing, examples::kPingStatus, examples::kReadTemperature,
        examples::kReadTemperatureStatus, examples::kWriteId, examples::kSyncWrite}) {
    EXPECT_EQ(frame.back(), SumByHand(frame));
    EXPECT_EQ(frame[3], frame.size() - 4);  // LENGTH = params + 2
    const Bytes params(frame.begin() + 5, frame.end() - 1);
    EXPECT_EQ(Checksum(frame[2], frame[3], frame[4], params), frame.back());
  }
}

TEST(DynamixelPacket, EncodesTheExamplesByteForByte) {
  EXPECT_EQ(EncodeInstruction(1, Instruction::kPing), examples::kPing);
  EXPECT_EQ(EncodeStatus(1, 0), examples::kPingStatus);
  EXPECT_EQ(EncodeInstruction(1, Instruction::kRead, Bytes{0x2B, 0x01}),
            examples::kReadTemperature);
  EXPECT_EQ(EncodeStatus(1, 0, Bytes{0x20}), examples::kReadTemperatureStatus);
  EXPECT_EQ(EncodeInstruction(1, Instruction::kWrite, Bytes{0x03, 0x00}), examples::kWriteId);
  const std::vector<SyncWriteEntry> entries = {{0, {0x10, 0x00, 0x50, 0x01}},
                                               {1, {0x20, 0x02, 0x60, 0x03}},
                                               {2, {0x30, 0x00, 0x70, 0x01}},
                                               {3, {0x20, 0x02, 0x80, 0x03}}};
  EXPECT_EQ(EncodeSyncWrite(0x1E, entries), examples::kSyncWrite);
}

Packet DecodeOne(const Bytes& frame) {
  const auto events = ParseAll(frame);
  EXPECT_EQ(events.size(), 1u);
  if (events.empty() || !events[0].ok()) {
    ADD_FAILURE() << "no packet";
    return {};
  }
  return *events[0].packet;
}

TEST(DynamixelPacket, DecodesTheExamples) {
  EXPECT_EQ(DecodeOne(examples::kPing), (Packet{1, 0x01, {}}));
  EXPECT_EQ(DecodeOne(examples::kPingStatus), (Packet{1, 0x00, {}}));
  EXPECT_EQ(DecodeOne(examples::kReadTemperature), (Packet{1, 0x02, {0x2B, 0x01}}));
  EXPECT_EQ(DecodeOne(examples::kReadTemperatureStatus), (Packet{1, 0x00, {0x20}}));
  EXPECT_EQ(DecodeOne(examples::kWriteId), (Packet{1, 0x03, {0x03, 0x00}}));
  const Packet sync = DecodeOne(examples::kSyncWrite);
  EXPECT_EQ(sync.id, kBroadcastId);
  EXPECT_EQ(sync.code, 0x83);
  EXPECT_EQ(sync.params.size(), 22u);
  // Decoding and encoding again gives the same bytes back.
  EXPECT_EQ(EncodeInstruction(sync.id, Instruction::kSyncWrite, sync.params), examples::kSyncWrite);
}

TEST(DynamixelPacket, NamesErrorBits) {
  EXPECT_EQ(ErrorBitNames(0), "none");
  EXPECT_EQ(ErrorBitNames(kAngleLimitError | kOverloadError), "angle limit, overload");
  EXPECT_EQ(ErrorBitNames(kInputVoltageError), "input voltage");
  EXPECT_EQ(ErrorBitNames(kInstructionError | kChecksumError | kRangeError | kOverheatingError),
            "overheating, range, checksum, instruction");
}

TEST(DynamixelParser, ReportsABadChecksumAndResyncsOnTheNextFrame) {
  Bytes stream = examples::kPingStatus;
  stream.back() ^= 0x01;
  stream.insert(stream.end(), examples::kReadTemperatureStatus.begin(),
                examples::kReadTemperatureStatus.end());
  const auto events = ParseAll(stream);
  ASSERT_GE(events.size(), 2u);
  EXPECT_FALSE(events[0].ok());
  EXPECT_EQ(events[0].error, ParseError::kBadChecksum);
  EXPECT_EQ(events[0].id, 1);
  ASSERT_TRUE(events.back().ok());
  EXPECT_EQ(*events.back().packet, (Packet{1, 0x00, {0x20}}));
}

TEST(DynamixelParser, SkipsNoiseBeforeAHeader) {
  // A lone FF is noise; so is the first FF of FF FF FF (the header starts one byte on).
  Bytes stream = {0x00, 0x13, 0xFF, 0x42, 0xFF};
  stream.insert(stream.end(), examples::kPing.begin(), examples::kPing.end());
  const auto events = ParseAll(stream);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].error, ParseError::kNoiseSkipped);
  EXPECT_EQ(events[0].skipped, 5u);
  ASSERT_TRUE(events[1].ok());
  EXPECT_EQ(events[1].packet->code, 0x01);
}

TEST(DynamixelParser, ATripleFfIsAHeaderOneByteOn) {
  Bytes stream = {0xFF};
  stream.insert(stream.end(), examples::kPing.begin(), examples::kPing.end());
  const auto events = ParseAll(stream);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].skipped, 1u);
  EXPECT_TRUE(events[1].ok());
}

TEST(DynamixelParser, ReportsATruncatedFrameAtTheEnd) {
  const Bytes half(examples::kReadTemperatureStatus.begin(),
                   examples::kReadTemperatureStatus.end() - 2);
  Parser parser;
  parser.Feed(half);
  EXPECT_FALSE(parser.Next().has_value());  // waits for the rest
  const auto end = parser.Finish();
  ASSERT_TRUE(end.has_value());
  EXPECT_EQ(end->error, ParseError::kTruncated);
  EXPECT_EQ(end->skipped, half.size());
}

TEST(DynamixelParser, ReportsALengthBelowTwo) {
  const auto events = ParseAll(Bytes{0xFF, 0xFF, 0x01, 0x01, 0x00, 0xFD});
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0].error, ParseError::kBadLength);
  for (const auto& e : events) EXPECT_FALSE(e.ok());
}

TEST(DynamixelParser, AssemblesAFrameFedOneByteAtATime) {
  Parser parser;
  std::optional<ParseEvent> got;
  for (size_t i = 0; i < examples::kSyncWrite.size(); ++i) {
    EXPECT_FALSE(got.has_value()) << "a packet before its last byte, at " << i;
    parser.Feed(std::span<const uint8_t>(&examples::kSyncWrite[i], 1));
    got = parser.Next();
  }
  ASSERT_TRUE(got.has_value() && got->ok());
  EXPECT_EQ(got->packet->params.size(), 22u);
}

}  // namespace
}  // namespace simloid::dynamixel
