#include "worker/net/session.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <map>
#include <mutex>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "common/wire.h"
#include "simloid/build_info.h"

namespace simloid::net {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// An unknown setup is asked for again after this long without a reply (lost on a reconnect).
constexpr milliseconds kSetupRetry{1000};
// Results kept for resending until acknowledged; beyond this the oldest are forgotten (the
// master recomputes them), so a long master outage cannot grow a worker without bound.
constexpr size_t kMaxUnacked = 10000;
// Messages read per wake-up before results and heartbeats get their turn.
constexpr int kMaxReadsPerTurn = 1000;

wire::Envelope ResultEnvelope(const JobResult& r, uint32_t credit) {
  wire::Envelope e;
  wire::Result* m = e.mutable_result();
  *m->mutable_key() = r.key;
  m->set_attempt(r.attempt);
  m->set_fitness(r.fitness);
  m->set_aborted(r.aborted);
  m->set_abort_reason(r.abort_reason);
  m->set_steps(r.steps);
  m->set_sim_seconds(r.sim_seconds);
  m->set_wall_seconds(r.wall_seconds);
  m->set_error(r.error);
  m->set_credit(credit);
  for (double f : r.episode_fitness) m->add_episode_fitness(f);
  return e;
}

}  // namespace

// Shared between the caller's (episode) thread and the socket thread.
struct Session::State {
  struct Held {
    Job job;
    uint64_t epoch = 0;  // the hello that counted this item as held
  };
  std::mutex mu;
  std::condition_variable cv;
  std::deque<Held> inbox;                             // GUARDED_BY(mu)
  std::deque<std::pair<JobResult, uint64_t>> outbox;  // GUARDED_BY(mu), with epoch
  std::optional<Held> running;                        // GUARDED_BY(mu)
  bool closing = false;    // Next() returns nullopt from now on; GUARDED_BY(mu)
  bool eval_done = false;  // the caller has left the loop; GUARDED_BY(mu)
};

Session::Session(SessionOptions options)
    : options_(std::move(options)), state_(std::make_unique<State>()) {
  if (options_.build_id.empty()) options_.build_id = build::kBuildId;
  if (options_.capacity == 0) options_.capacity = 1;
  wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  io_ = std::thread([this] { Loop(); });
}

Session::~Session() {
  RequestStop(false);
  {
    std::lock_guard lock(state_->mu);
    state_->eval_done = true;
  }
  uint64_t one = 1;
  (void)!write(wake_fd_, &one, sizeof one);
  if (io_.joinable()) io_.join();
  close(wake_fd_);
}

void Session::RequestStop(bool abandon) {
  int want = abandon ? 2 : 1;
  int cur = stop_.load();
  while (cur < want && !stop_.compare_exchange_weak(cur, want)) {
  }
  uint64_t one = 1;
  (void)!write(wake_fd_, &one, sizeof one);  // async-signal-safe
}

std::optional<Job> Session::Next(std::optional<JobResult>& result) {
  State& s = *state_;
  std::unique_lock lock(s.mu);
  if (result) {
    const uint64_t epoch = s.running ? s.running->epoch : 0;
    s.outbox.emplace_back(std::move(*result), epoch);
    result.reset();
  }
  s.running.reset();
  uint64_t one = 1;
  (void)!write(wake_fd_, &one, sizeof one);
  s.cv.wait(lock, [&] { return s.closing || !s.inbox.empty(); });
  if (s.closing) {
    s.eval_done = true;
    (void)!write(wake_fd_, &one, sizeof one);
    return std::nullopt;
  }
  s.running = std::move(s.inbox.front());
  s.inbox.pop_front();
  return s.running->job;
}

// The socket thread's side of the session, one method per message of proto/PROTOCOL.md. Only
// the socket thread touches a Link; what it shares with the episode thread is in State.
class Session::Link {
 public:
  explicit Link(Session& session)
      : session_(session), s_(*session.state_), options_(session.options_), who_(options_.name) {}

  // Until the session has stopped (or std::_Exit on an abandoned episode).
  void Run();

 private:
  struct Waiting {  // work whose setup is still being fetched
    wire::Work work;
    uint64_t epoch;
  };
  struct Unacked {  // a result sent but not yet acknowledged
    wire::Result result;
    uint64_t sent_epoch;
  };
  using Outbox = std::deque<std::pair<JobResult, uint64_t>>;

  // --- Connection: Hello, heartbeats, back-off. ---
  void Connect();
  void Send(const wire::Envelope& e);
  void SendHello();
  void SendHeartbeatIfSilent();
  void BackOff();
  // --- Messages from the master. ---
  void Receive();
  void Handle(const wire::Envelope& e);
  void OnWelcome(const wire::Welcome& welcome);
  void OnRehello();
  void OnWork(const wire::Work& work);
  void OnSetupReply(const wire::SetupReply& reply);
  void OnAck(const wire::Ack& ack);
  void OnReject(const wire::Reject& reject);
  void RequestSetup(const std::string& hash);
  void RetrySetupRequests();
  // --- Work to the episode thread, results back. ---
  void Deliver(const wire::Work& work, uint64_t epoch, std::shared_ptr<const Setup> setup);
  Outbox TakeOutbox();
  void Remember(wire::Result result, uint64_t sent_epoch);
  void FlushResults();
  void SayGoodbye(bool include_running);
  // Carries out a stop request; true once the loop may end.
  bool StopIfRequested(int stop);
  // False when the poll failed (the turn is skipped).
  bool WaitForTraffic();

  Session& session_;
  State& s_;
  const SessionOptions& options_;
  const std::string& who_;

  zmq::context_t ctx_{1};
  std::unique_ptr<zmq::socket_t> sock_;
  std::map<std::string, std::shared_ptr<const Setup>> setups_;  // by hash
  std::map<std::string, std::vector<Waiting>> waiting_;         // by setup hash
  std::map<std::string, Clock::time_point> asked_;              // setup requests in flight
  std::deque<Unacked> unacked_;
  uint64_t epoch_ = 0;  // bumped by every Hello
  milliseconds backoff_ = kReconnectInitial;
  Clock::time_point last_heard_ = Clock::now(), last_sent_ = Clock::now();
  bool goodbye_sent_ = false;
};

void Session::Loop() { Link(*this).Run(); }

void Session::Link::Run() {
  Connect();
  while (!StopIfRequested(session_.stop_.load())) {
    if (!WaitForTraffic()) continue;
    SendHeartbeatIfSilent();
    RetrySetupRequests();
    if (Clock::now() - last_heard_ > kLiveness && session_.stop_.load() == 0) BackOff();
  }
  if (sock_) {
    sock_->set(zmq::sockopt::linger, static_cast<int>(kGoodbyeLinger.count()));
    sock_.reset();
  }
}

void Session::Link::Connect() {
  sock_ = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::dealer);
  sock_->set(zmq::sockopt::linger, 0);
  sock_->set(zmq::sockopt::maxmsgsize, kTransportMaxMessageBytes);
  sock_->set(zmq::sockopt::rcvhwm, kWorkerQueueLimit);
  sock_->set(zmq::sockopt::sndhwm, kWorkerQueueLimit);
  if (!options_.server_public_key.empty()) {
    sock_->set(zmq::sockopt::curve_serverkey, options_.server_public_key);
    sock_->set(zmq::sockopt::curve_publickey, options_.public_key);
    sock_->set(zmq::sockopt::curve_secretkey, options_.secret_key);
  }
  sock_->connect(options_.endpoint);
  last_heard_ = Clock::now();
  SendHello();
}

void Session::Link::Send(const wire::Envelope& e) {
  if (!sock_) return;
  const std::string bytes = Encode(e);
  try {
    sock_->send(zmq::buffer(bytes), zmq::send_flags::dontwait);
    last_sent_ = Clock::now();
  } catch (const zmq::error_t& err) {
    spdlog::warn("{}: send failed: {}", who_, err.what());
  }
}

// Hello starts a new epoch: every item held now (queued, running, waiting for its setup) is
// counted by it, and the credit offered is the capacity not held.
void Session::Link::SendHello() {
  std::lock_guard lock(s_.mu);
  ++epoch_;
  size_t held = s_.inbox.size() + (s_.running ? 1 : 0);
  for (auto& h : s_.inbox) h.epoch = epoch_;
  if (s_.running) s_.running->epoch = epoch_;
  for (auto& [hash, list] : waiting_) {
    held += list.size();
    for (auto& w : list) w.epoch = epoch_;
  }
  const bool stopping = session_.stop_.load() > 0;
  wire::Envelope e;
  wire::Hello* h = e.mutable_hello();
  h->set_name(options_.name);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  h->set_host(host);
  h->set_pid(static_cast<uint32_t>(getpid()));
  h->set_cores(std::thread::hardware_concurrency());
  h->set_build_id(options_.build_id);
  h->set_credit(
      stopping || held >= options_.capacity ? 0 : static_cast<uint32_t>(options_.capacity - held));
  Send(e);
}

void Session::Link::SendHeartbeatIfSilent() {
  if (Clock::now() - last_sent_ < kHeartbeatInterval) return;
  wire::Envelope hb;
  hb.mutable_heartbeat();
  Send(hb);
}

// The master has been silent for kLiveness: close the socket, wait the back-off (doubling up to
// kReconnectMax, staying responsive to a stop request), connect and say hello again.
void Session::Link::BackOff() {
  spdlog::warn("{}: no word from master at {} for {} ms; reconnecting in {} ms", who_,
               options_.endpoint, kLiveness.count(), backoff_.count());
  sock_.reset();
  const auto wake_at = Clock::now() + backoff_;
  while (Clock::now() < wake_at && session_.stop_.load() == 0) {
    zmq::pollitem_t w[] = {{nullptr, session_.wake_fd_, ZMQ_POLLIN, 0}};
    auto left = std::chrono::duration_cast<milliseconds>(wake_at - Clock::now());
    try {
      zmq::poll(w, 1, std::max(milliseconds(1), left));
    } catch (const zmq::error_t&) {
    }
    if (w[0].revents & ZMQ_POLLIN) {
      uint64_t n;
      (void)!read(session_.wake_fd_, &n, sizeof n);
      // Results finished meanwhile wait for the master in unacked, sent after its Welcome.
      for (auto& [r, item_epoch] : TakeOutbox()) Remember(ResultEnvelope(r, 0).result(), 0);
    }
  }
  backoff_ = std::min(backoff_ * 2, kReconnectMax);
  session_.reconnects_.fetch_add(1);
  Connect();
}

// Polls the socket and the wake-up eventfd until the next heartbeat is due (at most 250 ms),
// then sends finished results and handles what the master sent.
bool Session::Link::WaitForTraffic() {
  const auto until_heartbeat = kHeartbeatInterval - (Clock::now() - last_sent_);
  long timeout =
      std::max<long>(1, std::chrono::duration_cast<milliseconds>(until_heartbeat).count());
  timeout = std::min<long>(timeout, 250);
  zmq::pollitem_t items[] = {{sock_ ? sock_->handle() : nullptr, 0, ZMQ_POLLIN, 0},
                             {nullptr, session_.wake_fd_, ZMQ_POLLIN, 0}};
  try {
    zmq::poll(items, 2, milliseconds(timeout));
  } catch (const zmq::error_t& err) {
    if (err.num() != EINTR) spdlog::warn("{}: poll: {}", who_, err.what());
    return false;
  }
  if (items[1].revents & ZMQ_POLLIN) {
    uint64_t n;
    (void)!read(session_.wake_fd_, &n, sizeof n);
  }
  FlushResults();
  if (items[0].revents & ZMQ_POLLIN) {
    Receive();
    FlushResults();
  }
  return true;
}

void Session::Link::Receive() {
  for (int k = 0; k < kMaxReadsPerTurn; ++k) {
    zmq::message_t msg;
    if (!sock_->recv(msg, zmq::recv_flags::dontwait)) break;
    last_heard_ = Clock::now();
    if (msg.more()) {
      // Drain the rest of a multi-frame message: it is not ours.
      zmq::message_t rest;
      while (msg.more() && sock_->recv(rest, zmq::recv_flags::dontwait) && rest.more()) {
      }
      spdlog::warn("{}: multi-frame message from master dropped", who_);
      continue;
    }
    auto e = Decode(msg.data(), msg.size());
    if (!e.ok()) {
      spdlog::warn("{}: message from master dropped: {}", who_, e.error().message);
      continue;
    }
    Handle(*e);
  }
}

void Session::Link::Handle(const wire::Envelope& e) {
  switch (e.body_case()) {
    case wire::Envelope::kWelcome: return OnWelcome(e.welcome());
    case wire::Envelope::kRehello: return OnRehello();
    case wire::Envelope::kWork: return OnWork(e.work());
    case wire::Envelope::kSetupReply: return OnSetupReply(e.setup_reply());
    case wire::Envelope::kAck: return OnAck(e.ack());
    case wire::Envelope::kReject: return OnReject(e.reject());
    case wire::Envelope::kHeartbeat: return;  // hearing anything is the heartbeat
    default:
      spdlog::warn("{}: unexpected message {} from master dropped", who_,
                   static_cast<int>(e.body_case()));
  }
}

// Session accepted: results the master may never have seen go again, without credit (this
// epoch's Hello already offered their slots).
void Session::Link::OnWelcome(const wire::Welcome& welcome) {
  backoff_ = kReconnectInitial;
  spdlog::info("{}: attached to {} (master {})", who_, options_.endpoint, welcome.build_id());
  for (Unacked& u : unacked_) {
    if (u.sent_epoch == epoch_) continue;
    wire::Envelope r;
    *r.mutable_result() = u.result;
    r.mutable_result()->set_credit(0);
    Send(r);
    u.sent_epoch = epoch_;
  }
}

void Session::Link::OnRehello() {
  if (session_.stop_.load() != 0) return;
  spdlog::info("{}: master does not know this worker; saying hello again", who_);
  SendHello();
}

void Session::Link::OnWork(const wire::Work& work) {
  auto it = setups_.find(work.setup_hash());
  if (it != setups_.end()) return Deliver(work, epoch_, it->second);
  waiting_[work.setup_hash()].push_back({work, epoch_});
  auto a = asked_.find(work.setup_hash());
  if (a == asked_.end() || Clock::now() - a->second > kSetupRetry) RequestSetup(work.setup_hash());
}

// The setup of waiting work (or an unasked one, cached all the same). Work whose setup cannot
// be used becomes an error result instead of being dropped: the master counts the attempt.
void Session::Link::OnSetupReply(const wire::SetupReply& reply) {
  const std::string& hash = reply.hash();
  asked_.erase(hash);
  std::shared_ptr<const Setup> setup;
  std::string error;
  if (reply.text().empty()) {
    error = "the master does not know setup " + hash;
  } else {
    auto parsed = ParseSetupText(reply.text(), "setup " + hash);
    // Files come with the setup and are used only if they hash to their names; a setup naming
    // a path is refused, never read from this machine's disk.
    for (const auto& f : reply.files()) {
      if (!parsed.ok()) break;
      if (Status st = PutSetupFile(f.sha256(), f.content()); !st.ok()) parsed = st.error();
    }
    if (parsed.ok()) {
      for (const auto& f : SetupFileFields(*parsed)) {
        if (!IsFileRef(*f.value)) {
          parsed = MakeError("setup " + hash + ": " + f.field + ": \"" + *f.value +
                             "\" is a path; a worker takes files only by hash");
          break;
        }
        if (!HasSetupFile(f.value->substr(7))) {
          parsed = MakeError("setup " + hash + ": " + f.field + ": " + *f.value +
                             " was not sent with the setup");
          break;
        }
      }
    }
    if (parsed.ok()) {
      setup = std::make_shared<const Setup>(std::move(*parsed));
      if (SetupHash(*setup) != hash)
        spdlog::warn("{}: setup {} hashes to {} here (different build?)", who_, hash,
                     SetupHash(*setup));
      setups_[hash] = setup;
    } else {
      error = parsed.error().message;
    }
  }
  auto list = waiting_.find(hash);
  if (list == waiting_.end()) return;
  std::vector<Waiting> items = std::move(list->second);
  waiting_.erase(list);
  for (Waiting& w : items) {
    if (setup) {
      Deliver(w.work, w.epoch, setup);
      continue;
    }
    spdlog::error("{}: cannot use setup {}: {}", who_, hash, error);
    JobResult r;
    r.key = w.work.key();
    r.attempt = w.work.attempt();
    r.error = error;
    std::lock_guard lock(s_.mu);
    s_.outbox.emplace_back(std::move(r), w.epoch);
  }
}

void Session::Link::OnAck(const wire::Ack& ack) {
  for (const wire::ItemKey& k : ack.keys()) {
    for (auto it = unacked_.begin(); it != unacked_.end(); ++it) {
      if (SameKey(it->result.key(), k)) {
        unacked_.erase(it);
        break;
      }
    }
  }
}

void Session::Link::OnReject(const wire::Reject& reject) {
  spdlog::error("{}: master rejected us: {} (master protocol {}, ours {})", who_, reject.reason(),
                reject.master_version(), kProtocolVersion);
  backoff_ = kReconnectMax;
  last_heard_ = Clock::now() - kLiveness - milliseconds(1);  // reconnect, slowly
}

void Session::Link::RequestSetup(const std::string& hash) {
  wire::Envelope req;
  req.mutable_setup_request()->set_hash(hash);
  Send(req);
  asked_[hash] = Clock::now();
}

// A request or its reply lost (e.g. on a reconnect) must not leave work waiting forever.
void Session::Link::RetrySetupRequests() {
  const auto now = Clock::now();
  for (auto& [hash, when] : asked_) {
    if (now - when <= kSetupRetry) continue;
    wire::Envelope req;
    req.mutable_setup_request()->set_hash(hash);
    Send(req);
    when = now;
  }
}

void Session::Link::Deliver(const wire::Work& work, uint64_t epoch,
                            std::shared_ptr<const Setup> setup) {
  Job job;
  job.key = work.key();
  job.attempt = work.attempt();
  job.genome.assign(work.genome().begin(), work.genome().end());
  job.setup = std::move(setup);
  job.episode_seed = work.episode_seed();
  {
    std::lock_guard lock(s_.mu);
    s_.inbox.push_back({std::move(job), epoch});
  }
  s_.cv.notify_one();
}

Session::Link::Outbox Session::Link::TakeOutbox() {
  Outbox ready;
  std::lock_guard lock(s_.mu);
  ready.swap(s_.outbox);
  return ready;
}

void Session::Link::Remember(wire::Result result, uint64_t sent_epoch) {
  unacked_.push_back({std::move(result), sent_epoch});
  if (unacked_.size() > kMaxUnacked) unacked_.pop_front();
}

// Finished results to the master. Credit comes back only for items the current Hello counted
// as held; a result from an earlier epoch was already offered again by the newer Hello.
void Session::Link::FlushResults() {
  const bool stopping = session_.stop_.load() > 0;
  for (auto& [r, item_epoch] : TakeOutbox()) {
    const uint32_t credit = !stopping && item_epoch == epoch_ ? 1 : 0;
    wire::Envelope e = ResultEnvelope(r, credit);
    Send(e);
    session_.results_sent_.fetch_add(1);
    Remember(e.result(), epoch_);
  }
}

// Goodbye returns the items this worker will not finish: queued ones, those waiting for a
// setup, and on abandon the running one.
void Session::Link::SayGoodbye(bool include_running) {
  wire::Envelope e;
  wire::Goodbye* g = e.mutable_goodbye();
  std::lock_guard lock(s_.mu);
  for (auto& h : s_.inbox) *g->add_returned() = h.job.key;
  s_.inbox.clear();
  for (auto& [hash, list] : waiting_)
    for (auto& w : list) *g->add_returned() = w.work.key();
  waiting_.clear();
  if (include_running && s_.running) *g->add_returned() = s_.running->job.key;
  Send(e);
  goodbye_sent_ = true;
}

// stop 1 (drain): Next() hands out nothing more; once the episode thread has left, the last
// results and Goodbye go out. stop 2 (abandon): Goodbye returns the running item too, and a
// process whose episode is still running exits at once (an episode cannot be interrupted).
bool Session::Link::StopIfRequested(int stop) {
  if (stop == 2 && !goodbye_sent_) {
    FlushResults();
    SayGoodbye(true);
    bool busy;
    {
      std::lock_guard lock(s_.mu);
      busy = s_.running.has_value() && !s_.eval_done;
      s_.closing = true;
    }
    s_.cv.notify_all();
    if (busy) {
      sock_->set(zmq::sockopt::linger, static_cast<int>(kGoodbyeLinger.count()));
      sock_.reset();
      ctx_.close();
      spdlog::info("{}: abandoned the running episode; exiting", who_);
      std::_Exit(0);
    }
  }
  if (stop == 0) return false;
  bool eval_done;
  {
    std::lock_guard lock(s_.mu);
    s_.closing = true;
    eval_done = s_.eval_done;
  }
  s_.cv.notify_all();
  if (!eval_done) return false;
  FlushResults();
  if (!goodbye_sent_) SayGoodbye(false);
  return true;
}

}  // namespace simloid::net
