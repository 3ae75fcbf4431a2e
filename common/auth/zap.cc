#include "common/auth/zap.h"

#include <chrono>
#include <vector>

#include <spdlog/spdlog.h>
#include <zmq_addon.hpp>

namespace simloid::auth {
namespace {

constexpr char kZapEndpoint[] = "inproc://zeromq.zap.01";

std::string Z85(const zmq::message_t& binary_key) {
  if (binary_key.size() != 32) return std::string();
  char out[kZ85KeyLength + 1] = {};
  if (!zmq_z85_encode(out, static_cast<const uint8_t*>(binary_key.data()), 32))
    return std::string();
  return out;
}

}  // namespace

std::string MakeUserId(const Admitted& who) {
  return std::string(RoleName(who.role)) + ":" + who.name;
}

std::optional<Admitted> ParseUserId(const std::string& user_id) {
  for (Role role : {Role::kWorker, Role::kOperator}) {
    const std::string prefix = std::string(RoleName(role)) + ":";
    if (user_id.compare(0, prefix.size(), prefix) == 0)
      return Admitted{role, user_id.substr(prefix.size())};
  }
  return std::nullopt;
}

ZapHandler::ZapHandler(zmq::context_t& ctx, std::shared_ptr<KeyRing> keys)
    : socket_(ctx, zmq::socket_type::rep), keys_(std::move(keys)) {}

Result<std::unique_ptr<ZapHandler>> ZapHandler::Start(zmq::context_t& ctx,
                                                      std::shared_ptr<KeyRing> keys) {
  std::unique_ptr<ZapHandler> h(new ZapHandler(ctx, std::move(keys)));
  try {
    h->socket_.set(zmq::sockopt::linger, 0);
    h->socket_.bind(kZapEndpoint);
  } catch (const zmq::error_t& e) {
    return MakeError(std::string("cannot start the ZAP handler: ") + e.what());
  }
  h->thread_ = std::thread([p = h.get()] { p->Serve(); });
  return h;
}

ZapHandler::~ZapHandler() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void ZapHandler::Serve() {
  auto last_log = std::chrono::steady_clock::now() - std::chrono::seconds(2);
  uint64_t unlogged = 0;
  while (!stop_.load()) {
    zmq::pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items, 1, std::chrono::milliseconds(100));
      if (!(items[0].revents & ZMQ_POLLIN)) continue;
      std::vector<zmq::message_t> request;
      if (!zmq::recv_multipart(socket_, std::back_inserter(request), zmq::recv_flags::dontwait))
        continue;
      // RFC 27: version, request id, domain, address, identity, mechanism, credentials...
      std::string status = "400", text = "unknown key", user_id;
      std::string address = request.size() > 3 ? request[3].to_string() : std::string();
      if (request.size() >= 7 && request[0].to_string_view() == "1.0" &&
          request[5].to_string_view() == "CURVE") {
        if (auto who = keys_->Find(Z85(request[6]))) {
          status = "200";
          text = "OK";
          user_id = MakeUserId(*who);
        }
      } else {
        text = "expected a CURVE handshake";
      }
      std::vector<zmq::const_buffer> reply = {
          zmq::str_buffer("1.0"),
          request.size() > 1 ? zmq::buffer(request[1].data(), request[1].size())
                             : zmq::str_buffer(""),
          zmq::buffer(status),
          zmq::buffer(text),
          zmq::buffer(user_id),
          zmq::str_buffer("")};
      zmq::send_multipart(socket_, reply);
      if (status == "200") {
        admitted_.fetch_add(1);
        continue;
      }
      refused_.fetch_add(1);
      ++unlogged;
      const auto now = std::chrono::steady_clock::now();
      if (now - last_log >= std::chrono::seconds(1)) {
        spdlog::warn("refused a connection from {}: {} ({} refused since the last line)", address,
                     text, unlogged);
        unlogged = 0;
        last_log = now;
      }
    } catch (const zmq::error_t& e) {
      if (e.num() == ETERM) return;
      spdlog::warn("ZAP handler: {}", e.what());
    }
  }
}

}  // namespace simloid::auth
