#pragma once
// evo-worker serve: RemoteSessions over TCP, one per connection.
//
// All sessions run on the thread that calls Run(), multiplexed with poll(). ODE's global state
// allows one World to step at a time per process anyway, so threads with a stepping mutex
// would buy no parallelism; one thread needs no locks, and a session's control period is a few
// physics steps (well under a millisecond at 0.01 s steps), so no session waits long for
// another. Run several servers for several cores.
//
// Everything a client controls is bounded: line length, buffered output, sessions, idle time.
// Bad input gets one "error ..." line; only over-long lines, a full server and idle clients are
// closed. Nothing a client sends stops the server.
#include <atomic>
#include <chrono>
#include <memory>
#include <string>

#include "common/status.h"
#include "proto/setup.pb.h"

namespace simloid::remote {

struct ServerOptions {
  std::string listen = "127.0.0.1:7000";  // host:port; port 0 picks a free one
  int max_sessions = 64;
  std::chrono::milliseconds idle_timeout{std::chrono::minutes(2)};
  size_t max_line_bytes = 4096;
};

class TcpServer {
 public:
  // Checks the setup (DescribeRobot) and binds. An Error names the setup field or the address.
  static Result<std::unique_ptr<TcpServer>> Create(const Setup& setup,
                                                   const ServerOptions& options);
  ~TcpServer();
  TcpServer(const TcpServer&) = delete;
  TcpServer& operator=(const TcpServer&) = delete;

  // The bound address, e.g. "127.0.0.1:7000".
  std::string address() const;
  int port() const;

  // Serves until Stop(). Returns an Error only when the listening socket fails.
  Status Run();
  // Safe from any thread and from a signal handler.
  void Stop();

  // Sessions open now (tests).
  int sessions() const { return sessions_.load(); }

 private:
  TcpServer() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<int> sessions_{0};
};

}  // namespace simloid::remote
