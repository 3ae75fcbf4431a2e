#include "worker/dynamixel/packet.h"

#include <algorithm>
#include <cassert>
#include <numeric>

namespace simloid::dynamixel {

std::string ErrorBitNames(uint8_t error) {
  static constexpr const char* kNames[8] = {"input voltage", "angle limit", "overheating", "range",
                                            "checksum",      "overload",    "instruction", "bit 7"};
  std::string out;
  for (int bit = 0; bit < 8; ++bit) {
    if (error & (1u << bit)) {
      if (!out.empty()) out += ", ";
      out += kNames[bit];
    }
  }
  return out.empty() ? "none" : out;
}

uint8_t Checksum(uint8_t id, uint8_t length, uint8_t code, std::span<const uint8_t> params) {
  unsigned sum = std::accumulate(params.begin(), params.end(), unsigned{id} + length + code);
  return static_cast<uint8_t>(~sum & 0xFF);
}

namespace {

std::vector<uint8_t> Frame(uint8_t id, uint8_t code, std::span<const uint8_t> params) {
  assert(params.size() <= 253);
  const auto length = static_cast<uint8_t>(params.size() + 2);
  std::vector<uint8_t> out{0xFF, 0xFF, id, length, code};
  out.insert(out.end(), params.begin(), params.end());
  out.push_back(Checksum(id, length, code, params));
  return out;
}

}  // namespace

std::vector<uint8_t> EncodeInstruction(uint8_t id, Instruction instruction,
                                       std::span<const uint8_t> params) {
  return Frame(id, static_cast<uint8_t>(instruction), params);
}

std::vector<uint8_t> EncodeStatus(uint8_t id, uint8_t error, std::span<const uint8_t> params) {
  return Frame(id, error, params);
}

std::vector<uint8_t> EncodeSyncWrite(uint8_t address, std::span<const SyncWriteEntry> entries) {
  assert(!entries.empty() && !entries.front().data.empty());
  const size_t per = entries.front().data.size();
  std::vector<uint8_t> params{address, static_cast<uint8_t>(per)};
  for (const SyncWriteEntry& e : entries) {
    assert(e.data.size() == per);
    params.push_back(e.id);
    params.insert(params.end(), e.data.begin(), e.data.end());
  }
  return EncodeInstruction(kBroadcastId, Instruction::kSyncWrite, params);
}

const char* ParseErrorName(ParseError error) {
  switch (error) {
    case ParseError::kBadChecksum: return "bad checksum";
    case ParseError::kBadLength: return "bad length";
    case ParseError::kTruncated: return "truncated";
    case ParseError::kNoiseSkipped: return "noise skipped";
  }
  return "?";
}

namespace {

ParseEvent Failure(ParseError error, uint8_t id, size_t skipped) {
  ParseEvent event;
  event.error = error;
  event.id = id;
  event.skipped = skipped;
  return event;
}

}  // namespace

void Parser::Feed(std::span<const uint8_t> bytes) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

std::optional<ParseEvent> Parser::Next() {
  // A header is FF FF followed by an id that is not FF: FF FF FF ... is a header one byte on
  // (the e-Manual forbids id 0xFF for that reason).
  size_t start = 0;
  while (start + 1 < buffer_.size() &&
         !(buffer_[start] == 0xFF && buffer_[start + 1] == 0xFF &&
           (start + 2 >= buffer_.size() || buffer_[start + 2] != 0xFF))) {
    ++start;
  }
  if (start + 1 >= buffer_.size() && start < buffer_.size() && buffer_[start] != 0xFF) {
    start = buffer_.size();
  }
  if (start > 0) {
    // A lone trailing FF may be the first half of a header: keep it.
    ParseEvent event = Failure(ParseError::kNoiseSkipped, 0, start);
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start));
    return event;
  }
  if (buffer_.size() < 4) return std::nullopt;
  const uint8_t id = buffer_[2];
  const uint8_t length = buffer_[3];
  if (length < 2) {
    buffer_.erase(buffer_.begin());
    return Failure(ParseError::kBadLength, id, 0);
  }
  const size_t total = 4u + length;
  if (buffer_.size() < total) return std::nullopt;
  const uint8_t code = buffer_[4];
  std::span<const uint8_t> params(buffer_.data() + 5, length - 2u);
  if (Checksum(id, length, code, params) != buffer_[total - 1]) {
    buffer_.erase(buffer_.begin());
    return Failure(ParseError::kBadChecksum, id, 0);
  }
  ParseEvent event;
  event.packet = Packet{id, code, {params.begin(), params.end()}};
  event.id = id;
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(total));
  return event;
}

std::optional<ParseEvent> Parser::Finish() {
  if (buffer_.empty()) return std::nullopt;
  ParseEvent event =
      Failure(ParseError::kTruncated, buffer_.size() > 2 ? buffer_[2] : uint8_t{0}, buffer_.size());
  buffer_.clear();
  return event;
}

std::vector<ParseEvent> ParseAll(std::span<const uint8_t> bytes) {
  Parser parser;
  parser.Feed(bytes);
  std::vector<ParseEvent> events;
  while (auto e = parser.Next()) events.push_back(std::move(*e));
  if (auto e = parser.Finish()) events.push_back(std::move(*e));
  return events;
}

}  // namespace simloid::dynamixel
