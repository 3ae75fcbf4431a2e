#pragma once
// The web view over HTTP (cpp-httplib, Debian's libcpp-httplib-dev): GET only, every page and
// script served from this process (our embedded assets and Debian's three.js), nothing fetched
// from elsewhere. Each request opens its own read-only Store connection, so the master's writes
// are never in the way, a damaged or replaced file shows as an error page, and the server
// keeps running.
#include <memory>
#include <string>
#include <thread>

#include "common/status.h"
#include "master/web/replay_service.h"

namespace httplib {
class Server;
}

namespace simloid::web {

struct ServerOptions {
  std::string db_path;
  std::string http = "127.0.0.1:8080";  // HOST:PORT; port 0 = any free port
  bool live = false;                    // run by evo-master (footer text only)
  ReplayServiceOptions replay;
};

// "HOST:PORT" or ":PORT" (host 127.0.0.1) or "PORT"; an error names what was expected.
Result<std::pair<std::string, int>> ParseHttpAddress(const std::string& text);

class Server {
 public:
  // Binds (the error names the address), then serves on a thread of its own.
  static Result<std::unique_ptr<Server>> Start(const ServerOptions& options);
  ~Server();  // Stop()
  void Stop();
  // http://HOST:PORT
  const std::string& url() const { return url_; }

 private:
  Server() = default;
  ServerOptions options_;
  std::unique_ptr<httplib::Server> http_;
  std::unique_ptr<ReplayService> replays_;
  std::thread thread_;
  std::string url_;
};

}  // namespace simloid::web
