#pragma once
// The wire contract's constants and the one way to turn bytes into an Envelope and back
// (proto/PROTOCOL.md). Every limit is named here with its reason.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/status.h"
#include "proto/protocol.pb.h"

namespace simloid::net {

// Bumped on any incompatible change of proto/protocol.proto.
inline constexpr uint32_t kProtocolVersion = 1;

// zguide: heartbeat every second; a peer silent for 3 intervals is gone ("3-5 is reasonable").
// One second keeps detection fast while costing ~1 small message per worker per second.
inline constexpr std::chrono::milliseconds kHeartbeatInterval{1000};
inline constexpr int kHeartbeatLiveness = 3;
inline constexpr std::chrono::milliseconds kLiveness = kHeartbeatInterval * kHeartbeatLiveness;

// Paranoid Pirate reconnect: 1 s doubling to 32 s, so a cluster of workers neither hammers a
// restarting master nor waits minutes after it is back.
inline constexpr std::chrono::milliseconds kReconnectInitial{1000};
inline constexpr std::chrono::milliseconds kReconnectMax{32000};

// The largest message we read: a setup text is kilobytes and a genome of 100k genes 800 KB.
inline constexpr size_t kMaxMessageBytes = size_t{4} << 20;
// ZeroMQ drops a peer sending more than this before we ever see it (bounds memory per peer).
inline constexpr int64_t kTransportMaxMessageBytes = int64_t{16} << 20;

// ZeroMQ high-water marks: messages queued before sends block or drop. The master's is per
// connection: an honest worker has at most kMaxSessionItems (master/scheduler/scheduler.h) results
// and a heartbeat in flight, so 10,000 never drop one of its, while a flooding peer is held to
// bounded memory (ZeroMQ stops reading it). A worker holds a few items at a time.
inline constexpr int kMasterQueueLimit = 10000;
inline constexpr int kWorkerQueueLimit = 100000;

// A finishing process flushes its goodbye for at most this long.
inline constexpr std::chrono::milliseconds kGoodbyeLinger{2000};

// Serializes with the current protocol version.
std::string Encode(wire::Envelope envelope);
// REQUIRES nothing of the bytes: anything not a complete, current-version Envelope with a body
// is an Error saying what was wrong (the caller logs it with the peer and drops the message).
// `version_seen` (optional) receives the version of a message that parsed, so that the master
// can answer a wrong version with Reject.
Result<wire::Envelope> Decode(const void* data, size_t size, uint32_t* version_seen = nullptr);

// Printable routing id, for logs ("peer 00a1b2c3d4").
std::string PeerName(std::string_view routing_id);

// tcp://0.0.0.0:P and tcp://*:P as a local client must connect to them.
std::string ConnectableEndpoint(const std::string& bound);

bool SameKey(const wire::ItemKey& a, const wire::ItemKey& b);
std::string KeyName(const wire::ItemKey& key);  // "run 1 gen 3 #7"

}  // namespace simloid::net
