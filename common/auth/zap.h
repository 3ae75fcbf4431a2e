#pragma once
// A ZAP handler (ZeroMQ RFC 27) for a CURVE server socket: a thread answering libzmq's
// authentication requests on inproc://zeromq.zap.01 of the server's context. A client is
// admitted when its public key is in the KeyRing; its connection then carries the ZAP user id
// "ROLE:NAME" (worker:NAME or operator:NAME), which the server reads per message
// (zmq_msg_gets "User-Id") to decide what that peer may do.
//
// Refused clients are logged at most once a second, with the count in between.
//
// Construct before the server socket binds (a CURVE server without a handler admits any
// key); destroy before the context.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include <zmq.hpp>

#include "common/auth/keys.h"

namespace simloid::auth {

class ZapHandler {
 public:
  // Binds the handler in `ctx` and starts its thread.
  static Result<std::unique_ptr<ZapHandler>> Start(zmq::context_t& ctx,
                                                   std::shared_ptr<KeyRing> keys);
  ~ZapHandler();

  uint64_t admitted() const { return admitted_.load(); }
  uint64_t refused() const { return refused_.load(); }

 private:
  ZapHandler(zmq::context_t& ctx, std::shared_ptr<KeyRing> keys);
  void Serve();

  zmq::socket_t socket_;
  std::shared_ptr<KeyRing> keys_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> admitted_{0}, refused_{0};
  std::thread thread_;
};

// The role a ZAP user id names ("worker:NAME", "operator:NAME"), or nullopt (no CURVE, or a
// user id not set by ZapHandler).
std::optional<Admitted> ParseUserId(const std::string& user_id);
std::string MakeUserId(const Admitted& who);

}  // namespace simloid::auth
