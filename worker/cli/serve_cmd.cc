// evo-worker serve: the robot of a setup for controllers in any language, over TCP
// (docs/tcp-control.md).
#include <signal.h>

#include <atomic>
#include <cstdio>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/setup_cli.h"
#include "worker/cli/commands.h"
#include "worker/remote/tcp_server.h"

namespace simloid::cli {
namespace {

std::atomic<remote::TcpServer*> g_server{nullptr};

void OnSignal(int) {
  if (remote::TcpServer* s = g_server.load()) s->Stop();
}

}  // namespace

int RunServe(ServeOptions& o) {
  // The log goes to stderr: stdout carries only the "listening on" line scripts read.
  spdlog::set_default_logger(spdlog::stderr_color_mt("serve"));
  int code = 0;
  auto setup = LoadSetupForCommand(o.setup, code);
  if (!setup) return code;
  if (!(o.idle_timeout_seconds > 0) || o.idle_timeout_seconds > 86400) {
    std::fprintf(stderr, "error: --idle-timeout: expected 0 < seconds <= 86400, got %g\n",
                 o.idle_timeout_seconds);
    return 2;
  }
  o.server.idle_timeout =
      std::chrono::milliseconds(static_cast<long long>(o.idle_timeout_seconds * 1000 + 0.5));
  auto server = remote::TcpServer::Create(*setup, o.server);
  if (!server) {
    std::fprintf(stderr, "error: %s\n", server.error().message.c_str());
    return 2;
  }
  // Scripts and tests read the bound address here (with --listen host:0 it is the only way).
  std::printf("listening on %s\n", (*server)->address().c_str());
  std::fflush(stdout);
  g_server.store(server->get());
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  spdlog::info("serve: setup \"{}\" on {}, at most {} sessions, idle timeout {} s", setup->name(),
               (*server)->address(), o.server.max_sessions, o.idle_timeout_seconds);
  Status st = (*server)->Run();
  g_server.store(nullptr);
  if (!st) {
    std::fprintf(stderr, "error: %s\n", st.error().message.c_str());
    return 1;
  }
  spdlog::info("serve: stopped");
  return 0;
}

}  // namespace simloid::cli
