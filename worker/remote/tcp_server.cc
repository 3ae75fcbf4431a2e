#include "worker/remote/tcp_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <list>

#include <spdlog/spdlog.h>

#include "worker/remote/remote_session.h"

namespace simloid::remote {
namespace {

using Clock = std::chrono::steady_clock;

// Output a client has not read yet: past this the session stops reading its commands, so a
// client that sends without reading cannot grow the server's memory (TCP pushes back on it).
constexpr size_t kMaxPendingOutput = 64 * 1024;
// Unprocessed input kept per connection beyond one line.
constexpr size_t kMaxPendingInput = 64 * 1024;
constexpr size_t kReadChunk = 16 * 1024;
// After accept() ran out of descriptors the listener rests this long instead of spinning.
constexpr auto kAcceptBackoff = std::chrono::milliseconds(100);

std::string PeerName(const sockaddr_storage& a) {
  char host[INET6_ADDRSTRLEN] = "?";
  int port = 0;
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    inet_ntop(AF_INET, &v4->sin_addr, host, sizeof(host));
    port = ntohs(v4->sin_port);
    return std::string(host) + ":" + std::to_string(port);
  }
  if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    inet_ntop(AF_INET6, &v6->sin6_addr, host, sizeof(host));
    port = ntohs(v6->sin6_port);
    return "[" + std::string(host) + "]:" + std::to_string(port);
  }
  return "?";
}

// Best effort for a connection about to be closed: one short line into an empty socket buffer.
void SendNow(int fd, const std::string& line) {
  [[maybe_unused]] ssize_t n = send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

}  // namespace

struct TcpServer::Impl {
  struct Conn {
    int fd = -1;
    std::string peer;
    std::string in;
    size_t in_pos = 0;   // start of the first unprocessed byte
    size_t scanned = 0;  // bytes after in_pos known to hold no '\n'
    std::string out;
    size_t out_sent = 0;
    std::unique_ptr<RemoteSession> session;
    Clock::time_point last_input;
    bool closing = false;  // close once `out` is sent
    bool dead = false;     // close now
    std::string why;       // for the log
  };

  ServerOptions options;
  std::shared_ptr<const Setup> setup;
  std::shared_ptr<const RobotInfo> robot;
  int listen_fd = -1;
  int wake_read = -1, wake_write = -1;
  std::string address;
  int port = 0;
  std::list<Conn> conns;
  Clock::time_point accept_paused_until{};
  std::atomic<int>* session_count = nullptr;

  ~Impl() {
    for (Conn& c : conns) close(c.fd);
    if (listen_fd >= 0) close(listen_fd);
    if (wake_read >= 0) close(wake_read);
    if (wake_write >= 0) close(wake_write);
  }

  void Drop(Conn& c, const std::string& why) {
    if (!c.dead) {
      c.dead = true;
      c.why = why;
    }
  }

  void CloseAfterReply(Conn& c, const std::string& line) {
    c.out += line;
    c.closing = true;
  }

  void AcceptAll() {
    for (;;) {
      sockaddr_storage addr{};
      socklen_t len = sizeof(addr);
      const int fd = accept4(listen_fd, reinterpret_cast<sockaddr*>(&addr), &len,
                             SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) {
          spdlog::warn("serve: accept: {}: not accepting for {} ms", std::strerror(errno),
                       kAcceptBackoff.count());
          accept_paused_until = Clock::now() + kAcceptBackoff;
        }
        return;  // EAGAIN, or a connection that went away before we took it
      }
      const std::string peer = PeerName(addr);
      if (static_cast<int>(conns.size()) >= options.max_sessions) {
        spdlog::info("serve: {}: refused, server full ({} sessions)", peer, options.max_sessions);
        SendNow(fd, "error server full (" + std::to_string(options.max_sessions) +
                        " sessions): try again later\n");
        close(fd);
        continue;
      }
      const int one = 1;
      // A sense-think-act round trip is two small writes: Nagle would hold each one back.
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      Conn& c = conns.emplace_back();
      c.fd = fd;
      c.peer = peer;
      c.session = std::make_unique<RemoteSession>(setup, robot);
      c.out = c.session->Greeting();
      c.last_input = Clock::now();
      session_count->store(static_cast<int>(conns.size()));
      spdlog::info("serve: {}: session open ({} now)", peer, conns.size());
    }
  }

  void Read(Conn& c) {
    char buf[kReadChunk];
    while (c.in.size() - c.in_pos < kMaxPendingInput + options.max_line_bytes) {
      const ssize_t n = recv(c.fd, buf, sizeof(buf), 0);
      if (n > 0) {
        c.in.append(buf, static_cast<size_t>(n));
        c.last_input = Clock::now();
        continue;
      }
      if (n == 0) {
        Drop(c, "client closed the connection");
        return;
      }
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK)
        Drop(c, std::string("recv: ") + std::strerror(errno));
      return;
    }
  }

  void Process(Conn& c) {
    while (!c.closing && !c.dead && c.out.size() - c.out_sent < kMaxPendingOutput) {
      const size_t from = c.in_pos + c.scanned;
      const size_t nl = c.in.find('\n', from);
      if (nl == std::string::npos) {
        c.scanned = c.in.size() - c.in_pos;
        if (c.scanned > options.max_line_bytes) {
          CloseAfterReply(c, "error line longer than " + std::to_string(options.max_line_bytes) +
                                 " bytes: closing\n");
          c.why = "over-long line";
        }
        break;
      }
      const std::string_view line(c.in.data() + c.in_pos, nl - c.in_pos);
      c.in_pos = nl + 1;
      c.scanned = 0;
      if (line.size() > options.max_line_bytes) {
        CloseAfterReply(c, "error line longer than " + std::to_string(options.max_line_bytes) +
                               " bytes: closing\n");
        c.why = "over-long line";
        break;
      }
      if (!c.session->Handle(line, c.out)) {
        c.closing = true;
        c.why = "quit";
      }
    }
    if (c.in_pos > 0 && (c.in_pos == c.in.size() || c.in_pos > kReadChunk)) {
      c.in.erase(0, c.in_pos);
      c.in_pos = 0;
    }
  }

  void Flush(Conn& c) {
    while (!c.dead && c.out_sent < c.out.size()) {
      const ssize_t n =
          send(c.fd, c.out.data() + c.out_sent, c.out.size() - c.out_sent, MSG_NOSIGNAL);
      if (n > 0) {
        c.out_sent += static_cast<size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
      Drop(c, std::string("send: ") + std::strerror(errno));
      return;
    }
    if (c.out_sent == c.out.size()) {
      c.out.clear();
      c.out_sent = 0;
      if (c.closing) Drop(c, c.why.empty() ? "closed" : c.why);
    }
  }

  void CheckIdle(Conn& c, Clock::time_point now) {
    if (c.dead || now - c.last_input < options.idle_timeout) return;
    if (c.closing) {
      Drop(c, "did not read its last reply");
      return;
    }
    const double seconds = std::chrono::duration<double>(options.idle_timeout).count();
    char text[64];
    std::snprintf(text, sizeof(text), "%g", seconds);
    CloseAfterReply(c, std::string("error idle for ") + text + " s: closing\n");
    c.why = "idle timeout";
    c.last_input = now;  // the closing reply gets its own idle period to be read
  }

  int PollTimeoutMs(Clock::time_point now) const {
    Clock::time_point next = Clock::time_point::max();
    for (const Conn& c : conns) next = std::min(next, c.last_input + options.idle_timeout);
    if (accept_paused_until > now) next = std::min(next, accept_paused_until);
    if (next == Clock::time_point::max()) return -1;
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count() + 1;
    return static_cast<int>(std::clamp<long long>(ms, 0, 60'000));
  }

  Status Run() {
    std::vector<pollfd> fds;
    std::vector<Conn*> polled;
    for (;;) {
      const Clock::time_point now = Clock::now();
      fds.clear();
      polled.clear();
      fds.push_back({wake_read, POLLIN, 0});
      const bool accepting = accept_paused_until <= now;
      fds.push_back({accepting ? listen_fd : -1, POLLIN, 0});
      for (Conn& c : conns) {
        short events = 0;
        const bool room = c.in.size() - c.in_pos < kMaxPendingInput + options.max_line_bytes;
        if (!c.closing && room) events |= POLLIN;
        if (c.out_sent < c.out.size()) events |= POLLOUT;
        fds.push_back({c.fd, events, 0});
        polled.push_back(&c);
      }
      const int ready = poll(fds.data(), fds.size(), PollTimeoutMs(now));
      if (ready < 0) {
        if (errno == EINTR) continue;
        return MakeError(std::string("serve: poll: ") + std::strerror(errno));
      }
      if (fds[0].revents & POLLIN) {
        char buf[64];
        while (read(wake_read, buf, sizeof(buf)) > 0) {
        }
        return Status::Ok();
      }
      if (fds[1].revents & POLLIN) AcceptAll();
      if (fds[1].revents & (POLLERR | POLLNVAL)) {
        return MakeError("serve: the listening socket on " + address + " failed");
      }
      for (size_t i = 0; i < polled.size(); ++i) {
        Conn& c = *polled[i];
        const short re = fds[i + 2].revents;
        if (re & POLLNVAL) Drop(c, "invalid descriptor");
        if (re & POLLIN) Read(c);
        if ((re & (POLLERR | POLLHUP)) && !(re & POLLIN)) Drop(c, "connection reset");
        if (re & POLLOUT) Flush(c);
      }
      const Clock::time_point after = Clock::now();
      for (Conn& c : conns) {
        Process(c);
        Flush(c);
        CheckIdle(c, after);
        Flush(c);
      }
      for (auto it = conns.begin(); it != conns.end();) {
        if (!it->dead) {
          ++it;
          continue;
        }
        close(it->fd);
        spdlog::info("serve: {}: session closed: {} ({} left)", it->peer, it->why,
                     conns.size() - 1);
        it = conns.erase(it);
        session_count->store(static_cast<int>(conns.size()));
      }
    }
  }
};

Result<std::unique_ptr<TcpServer>> TcpServer::Create(const Setup& setup,
                                                     const ServerOptions& options) {
  if (options.max_sessions < 1) return MakeError("--max-sessions: must be at least 1");
  if (options.idle_timeout.count() <= 0) return MakeError("--idle-timeout: must be positive");
  auto robot = DescribeRobot(setup);
  if (!robot) return robot.error();

  const std::string& listen = options.listen;
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == listen.size()) {
    return MakeError("--listen \"" + listen + "\": expected host:port, e.g. 127.0.0.1:7000");
  }
  std::string host = listen.substr(0, colon);
  const std::string port = listen.substr(colon + 1);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (int rc = getaddrinfo(host.c_str(), port.c_str(), &hints, &found); rc != 0) {
    return MakeError("--listen \"" + listen + "\": " + gai_strerror(rc));
  }
  std::unique_ptr<TcpServer> server(new TcpServer());
  server->impl_ = std::make_unique<Impl>();
  Impl& im = *server->impl_;
  im.options = options;
  im.setup = std::make_shared<const Setup>(setup);
  im.robot = *robot;
  im.session_count = &server->sessions_;
  std::string last_error = "no address";
  for (addrinfo* a = found; a != nullptr && im.listen_fd < 0; a = a->ai_next) {
    const int fd =
        socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      last_error = std::strerror(errno);
      continue;
    }
    const int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    if (bind(fd, a->ai_addr, a->ai_addrlen) != 0 || ::listen(fd, 128) != 0) {
      last_error = std::strerror(errno);
      close(fd);
      continue;
    }
    im.listen_fd = fd;
  }
  freeaddrinfo(found);
  if (im.listen_fd < 0) return MakeError("--listen \"" + listen + "\": " + last_error);
  sockaddr_storage bound{};
  socklen_t len = sizeof(bound);
  getsockname(im.listen_fd, reinterpret_cast<sockaddr*>(&bound), &len);
  im.address = PeerName(bound);
  im.port = bound.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port)
                                        : ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_NONBLOCK | O_CLOEXEC) != 0) {
    return MakeError(std::string("serve: pipe: ") + std::strerror(errno));
  }
  im.wake_read = pipe_fds[0];
  im.wake_write = pipe_fds[1];
  return server;
}

TcpServer::~TcpServer() = default;
std::string TcpServer::address() const { return impl_->address; }
int TcpServer::port() const { return impl_->port; }
Status TcpServer::Run() { return impl_->Run(); }

void TcpServer::Stop() {
  const char b = 1;
  [[maybe_unused]] ssize_t n = write(impl_->wake_write, &b, 1);
}

}  // namespace simloid::remote
