// worker/net/session.h against a real ZeroMQ ROUTER on 127.0.0.1 (an ephemeral port) that the
// test drives message by message as PROTOCOL.md's master would: credit only for the current
// hello, unacknowledged results again after every Welcome, unknown setups asked for again.
#include "worker/net/session.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "common/wire.h"

namespace simloid::net {
namespace {

using namespace std::chrono_literals;
using Body = wire::Envelope::BodyCase;

// Every wait is bounded: a session that never sends what the test waits for fails the test.
constexpr auto kWait = 20s;

class FakeMaster {
 public:
  FakeMaster() : sock_(ctx_, zmq::socket_type::router) {
    sock_.set(zmq::sockopt::linger, 0);
    sock_.bind("tcp://127.0.0.1:0");
    endpoint_ = sock_.get(zmq::sockopt::last_endpoint);
  }
  const std::string& endpoint() const { return endpoint_; }

  // The next message from the worker other than a heartbeat; it must be `body`.
  wire::Envelope Expect(Body body) {
    const auto deadline = std::chrono::steady_clock::now() + kWait;
    while (std::chrono::steady_clock::now() < deadline) {
      zmq::pollitem_t items[] = {{sock_.handle(), 0, ZMQ_POLLIN, 0}};
      zmq::poll(items, 1, 100ms);
      if (!(items[0].revents & ZMQ_POLLIN)) continue;
      zmq::message_t id, msg;
      EXPECT_TRUE(sock_.recv(id));
      EXPECT_TRUE(sock_.recv(msg));
      peer_ = id.to_string();
      auto e = Decode(msg.data(), msg.size());
      EXPECT_TRUE(e.ok()) << e.error().message;
      if (!e.ok() || e->body_case() == Body::kHeartbeat) continue;
      EXPECT_EQ(e->body_case(), body) << "got " << e->ShortDebugString();
      return *e;
    }
    ADD_FAILURE() << "no message " << static_cast<int>(body) << " from the worker";
    return {};
  }

  void Send(const wire::Envelope& e) {
    const std::string bytes = Encode(e);
    sock_.send(zmq::buffer(peer_), zmq::send_flags::sndmore);
    sock_.send(zmq::buffer(bytes), zmq::send_flags::none);
  }
  void SendWelcome() {
    wire::Envelope e;
    e.mutable_welcome()->set_build_id("test-master");
    Send(e);
  }
  void SendRehello() {
    wire::Envelope e;
    e.mutable_rehello();
    Send(e);
  }
  void SendWork(uint32_t index, const std::string& setup_hash) {
    wire::Envelope e;
    wire::Work* w = e.mutable_work();
    w->mutable_key()->set_run(1);
    w->mutable_key()->set_index(index);
    w->set_attempt(1);
    w->add_genome(0.5);
    w->set_setup_hash(setup_hash);
    w->set_episode_seed(7);
    Send(e);
  }
  void SendSetup(const std::string& hash, const std::string& text,
                 const std::map<std::string, std::string>& files = {}) {
    wire::Envelope e;
    e.mutable_setup_reply()->set_hash(hash);
    e.mutable_setup_reply()->set_text(text);
    for (const auto& [sha256, content] : files) {
      wire::SetupFile* f = e.mutable_setup_reply()->add_files();
      f->set_sha256(sha256);
      f->set_content(content);
    }
    Send(e);
  }
  void SendAck(uint32_t index) {
    wire::Envelope e;
    wire::ItemKey* k = e.mutable_ack()->add_keys();
    k->set_run(1);
    k->set_index(index);
    Send(e);
  }

 private:
  zmq::context_t ctx_{1};
  zmq::socket_t sock_;
  std::string endpoint_;
  std::string peer_;
};

// The episode side: takes jobs from Next() and returns each one's result (fitness = index)
// only when the test releases it, so the test decides what is running when.
class Episodes {
 public:
  explicit Episodes(Session& session) : session_(session), thread_([this] { Loop(); }) {}
  ~Episodes() { Finish(); }

  Job Started() {
    std::unique_lock lock(mu_);
    EXPECT_TRUE(cv_.wait_for(lock, kWait, [&] { return !started_.empty(); }));
    if (started_.empty()) return {};
    Job job = std::move(started_.front());
    started_.pop_front();
    return job;
  }
  void ReleaseOne() {
    std::lock_guard lock(mu_);
    ++released_;
    cv_.notify_all();
  }
  void Finish() {
    if (!thread_.joinable()) return;
    session_.RequestStop(false);
    {
      std::lock_guard lock(mu_);
      stopping_ = true;
      cv_.notify_all();
    }
    thread_.join();
  }

 private:
  void Loop() {
    std::optional<JobResult> result;
    while (auto job = session_.Next(result)) {
      std::unique_lock lock(mu_);
      started_.push_back(*job);
      cv_.notify_all();
      cv_.wait(lock, [&] { return released_ > 0 || stopping_; });
      if (released_ > 0) --released_;
      JobResult r;
      r.key = job->key;
      r.attempt = job->attempt;
      r.fitness = job->key.index();
      r.error = job->setup ? "" : "no setup";
      result = std::move(r);
    }
  }

  Session& session_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> started_;
  int released_ = 0;
  bool stopping_ = false;
  std::thread thread_;
};

SessionOptions Options(const FakeMaster& master) {
  SessionOptions o;
  o.endpoint = master.endpoint();
  o.name = "test-worker";
  o.capacity = 1;
  o.build_id = "test-build";
  return o;
}

// The default setup as a master serves it: its files (the shipped robot) named by content.
struct ServedSetup {
  std::string text, hash;
  std::map<std::string, std::string> files;
};
const ServedSetup& Served() {
  static const ServedSetup served = [] {
    Setup setup = DefaultSetup();
    auto files = BundleSetupFiles(setup);
    EXPECT_TRUE(files.ok()) << files.error().message;
    ServedSetup s;
    if (files.ok()) s.files = std::move(*files);
    s.text = SetupToText(setup);
    s.hash = SetupHash(setup);
    return s;
  }();
  return served;
}
std::string SetupText() { return Served().text; }
std::string Hash() { return Served().hash; }

// Each Hello offers the capacity not already held; a result returns credit only when the
// current hello counted its item as held, so credit never exceeds the capacity.
TEST(Session, CreditOnlyForItemsOfTheCurrentHello) {
  FakeMaster master;
  Session session(Options(master));
  Episodes episodes(session);
  EXPECT_EQ(master.Expect(Body::kHello).hello().credit(), 1u);
  master.SendWelcome();
  master.SendWork(0, Hash());
  EXPECT_EQ(master.Expect(Body::kSetupRequest).setup_request().hash(), Hash());
  master.SendSetup(Hash(), SetupText(), Served().files);
  EXPECT_EQ(episodes.Started().key.index(), 0u);

  // Hello again while item 0 runs: it is held, so the new hello offers nothing more...
  master.SendRehello();
  EXPECT_EQ(master.Expect(Body::kHello).hello().credit(), 0u);
  master.SendWelcome();
  // ...and its result, counted by the current hello, gives the credit back.
  episodes.ReleaseOne();
  wire::Envelope r0 = master.Expect(Body::kResult);
  EXPECT_EQ(r0.result().key().index(), 0u);
  EXPECT_EQ(r0.result().fitness(), 0.0);
  EXPECT_EQ(r0.result().credit(), 1u);

  // Not acknowledged: after the next hello (which offers the full capacity again) the result is
  // sent once more, without credit, since that hello already offered its slot.
  master.SendRehello();
  EXPECT_EQ(master.Expect(Body::kHello).hello().credit(), 1u);
  master.SendWelcome();
  wire::Envelope again = master.Expect(Body::kResult);
  EXPECT_EQ(again.result().key().index(), 0u);
  EXPECT_EQ(again.result().credit(), 0u);
  master.SendAck(0);

  master.SendWork(1, Hash());  // the setup is known now: no request
  EXPECT_EQ(episodes.Started().key.index(), 1u);
  episodes.ReleaseOne();
  wire::Envelope r1 = master.Expect(Body::kResult);
  EXPECT_EQ(r1.result().key().index(), 1u);
  EXPECT_EQ(r1.result().credit(), 1u);
  episodes.Finish();
}

// A master that lost the results (restarted before committing) sees them again after every
// Welcome until it acknowledges them; acknowledged ones are not sent again.
TEST(Session, ResendsUnacknowledgedResultsAfterEachWelcome) {
  FakeMaster master;
  Session session(Options(master));
  Episodes episodes(session);
  master.Expect(Body::kHello);
  master.SendWelcome();
  master.SendSetup(Hash(), SetupText(), Served().files);  // unasked: cached all the same
  for (uint32_t index : {3u, 4u}) {
    master.SendWork(index, Hash());
    EXPECT_EQ(episodes.Started().key.index(), index);
    episodes.ReleaseOne();
    EXPECT_EQ(master.Expect(Body::kResult).result().key().index(), index);
  }
  master.SendAck(3);

  master.SendRehello();
  master.Expect(Body::kHello);
  master.SendWelcome();
  wire::Envelope resent = master.Expect(Body::kResult);
  EXPECT_EQ(resent.result().key().index(), 4u);  // 3 was acknowledged
  EXPECT_EQ(resent.result().fitness(), 4.0);
  EXPECT_EQ(resent.result().credit(), 0u);
  master.SendAck(4);

  // Nothing left unacknowledged: the next Welcome brings no result. Item 5's result arriving
  // as the next message proves that no resend came before it.
  master.SendRehello();
  master.Expect(Body::kHello);
  master.SendWelcome();
  master.SendWork(5, Hash());
  EXPECT_EQ(episodes.Started().key.index(), 5u);
  episodes.ReleaseOne();
  EXPECT_EQ(master.Expect(Body::kResult).result().key().index(), 5u);
  episodes.Finish();
}

// A SetupRequest lost on the way (or its reply) is sent again until the setup arrives; a
// setup the master does not know becomes an error result, not a silently dropped item.
TEST(Session, AsksForAnUnknownSetupAgainUntilItArrives) {
  FakeMaster master;
  Session session(Options(master));
  Episodes episodes(session);
  master.Expect(Body::kHello);
  master.SendWelcome();
  master.SendWork(0, Hash());
  EXPECT_EQ(master.Expect(Body::kSetupRequest).setup_request().hash(), Hash());
  // No reply: the request comes again.
  EXPECT_EQ(master.Expect(Body::kSetupRequest).setup_request().hash(), Hash());
  master.SendSetup(Hash(), SetupText(), Served().files);
  Job job = episodes.Started();
  EXPECT_EQ(job.key.index(), 0u);
  ASSERT_NE(job.setup, nullptr);
  EXPECT_EQ(SetupHash(*job.setup), Hash());
  EXPECT_EQ(job.episode_seed, 7u);
  episodes.ReleaseOne();
  EXPECT_EQ(master.Expect(Body::kResult).result().credit(), 1u);

  master.SendWork(1, "no-such-setup");
  EXPECT_EQ(master.Expect(Body::kSetupRequest).setup_request().hash(), "no-such-setup");
  master.SendSetup("no-such-setup", "");  // the master does not know it either
  wire::Envelope failed = master.Expect(Body::kResult);
  EXPECT_EQ(failed.result().key().index(), 1u);
  EXPECT_NE(failed.result().error().find("does not know setup no-such-setup"), std::string::npos)
      << failed.result().error();
  EXPECT_EQ(failed.result().credit(), 1u);
  episodes.Finish();
}

// A setup's files are used only if they hash to their names. A damaged copy (or a setup that
// names a path on the master's disk) fails the work waiting for it and is not kept: the next
// work for that setup asks for it again, and the good copy is used.
TEST(Session, RefusesADamagedFileAndAsksForTheSetupAgain) {
  FakeMaster master;
  Session session(Options(master));
  Episodes episodes(session);
  master.Expect(Body::kHello);
  master.SendWelcome();
  master.SendWork(0, Hash());
  EXPECT_EQ(master.Expect(Body::kSetupRequest).setup_request().hash(), Hash());
  std::map<std::string, std::string> damaged = Served().files;
  ASSERT_EQ(damaged.size(), 1u);
  damaged.begin()->second += " ";
  master.SendSetup(Hash(), SetupText(), damaged);
  wire::Envelope failed = master.Expect(Body::kResult);
  EXPECT_EQ(failed.result().key().index(), 0u);
  EXPECT_NE(failed.result().error().find("damaged copy, not used"), std::string::npos)
      << failed.result().error();

  master.SendWork(1, Hash());
  EXPECT_EQ(master.Expect(Body::kSetupRequest).setup_request().hash(), Hash());
  master.SendSetup(Hash(), SetupText(), Served().files);
  Job job = episodes.Started();
  EXPECT_EQ(job.key.index(), 1u);
  ASSERT_NE(job.setup, nullptr);
  EXPECT_EQ(SetupHash(*job.setup), Hash());
  episodes.ReleaseOne();
  EXPECT_EQ(master.Expect(Body::kResult).result().error(), "");

  // A setup naming a path is refused, not read from this machine's disk.
  const std::string by_path = SetupToText(DefaultSetup());
  master.SendWork(2, "by-path");
  EXPECT_EQ(master.Expect(Body::kSetupRequest).setup_request().hash(), "by-path");
  master.SendSetup("by-path", by_path);
  wire::Envelope refused = master.Expect(Body::kResult);
  EXPECT_EQ(refused.result().key().index(), 2u);
  EXPECT_NE(refused.result().error().find(
                "robot.model: \"bioloid.urdf\" is a path; a worker takes files only by hash"),
            std::string::npos)
      << refused.result().error();
  episodes.Finish();
}

}  // namespace
}  // namespace simloid::net
