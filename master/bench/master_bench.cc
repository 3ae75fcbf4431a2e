// master_bench: the two figures of the README, each measured in one run of this program.
//
//  1. Master capacity: the real Master (dispatch + result + durable group commit, WAL,
//     synchronous=FULL) on its own thread, served by many in-process clients that answer
//     every work item at once (an instant task). Counted: evaluations durable in the file per
//     second (the runs row, which only commits update), and acknowledgements the clients got.
//  2. Worker scaling: evo-master with 1 local evo-worker, then with 2, on real physics
//     episodes; evaluations per second of each, and their ratio.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <zmq.hpp>

#include "common/setup_loader.h"
#include "common/wire.h"
#include "master/broker/master.h"
#include "master/store/store.h"

namespace {

using namespace simloid;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

uint64_t DurableEvaluations(const std::string& db, const std::string& run) {
  auto store = store::Store::Open(db, store::Store::Mode::kReadOnly);
  if (!store.ok()) return 0;
  auto r = (*store)->FindRun(run);
  return r.ok() ? r->evaluations : 0;
}

// A group of in-process clients on one thread: each socket says hello with `credit` and
// answers every Work with a Result at once.
void ClientGroup(const std::string& endpoint, int sockets, uint32_t credit, std::atomic<bool>& stop,
                 std::atomic<uint64_t>& acks) {
  zmq::context_t ctx(1);
  std::vector<zmq::socket_t> socks;
  for (int k = 0; k < sockets; ++k) {
    socks.emplace_back(ctx, zmq::socket_type::dealer);
    socks.back().set(zmq::sockopt::linger, 0);
    socks.back().connect(endpoint);
    wire::Envelope hello;
    hello.mutable_hello()->set_name("bench-" + std::to_string(k));
    hello.mutable_hello()->set_credit(credit);
    hello.mutable_hello()->set_build_id("bench");
    socks.back().send(zmq::buffer(net::Encode(hello)), zmq::send_flags::none);
  }
  std::vector<zmq::pollitem_t> items;
  for (auto& s : socks) items.push_back({s.handle(), 0, ZMQ_POLLIN, 0});
  wire::Envelope in, out;
  while (!stop.load()) {
    zmq::poll(items.data(), items.size(), std::chrono::milliseconds(50));
    for (size_t k = 0; k < socks.size(); ++k) {
      if (!(items[k].revents & ZMQ_POLLIN)) continue;
      zmq::message_t msg;
      while (socks[k].recv(msg, zmq::recv_flags::dontwait)) {
        if (!in.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) continue;
        if (in.has_work()) {
          double f = 0;
          for (double g : in.work().genome()) f -= g * g;  // the instant task: sphere
          out.Clear();
          wire::Result* r = out.mutable_result();
          *r->mutable_key() = in.work().key();
          r->set_attempt(in.work().attempt());
          r->set_fitness(f);
          r->set_credit(1);
          socks[k].send(zmq::buffer(net::Encode(out)), zmq::send_flags::dontwait);
        } else if (in.has_ack()) {
          acks.fetch_add(static_cast<uint64_t>(in.ack().keys_size()));
        } else if (in.has_heartbeat()) {
          out.Clear();
          out.mutable_heartbeat();
          socks[k].send(zmq::buffer(net::Encode(out)), zmq::send_flags::dontwait);
        }
      }
    }
  }
}

int Capacity(const fs::path& dir, int clients, int threads, uint32_t credit, uint32_t population,
             uint32_t selection, double seconds) {
  const std::string db = (dir / "capacity.db").string();
  fs::remove(db);
  master::MasterOptions options;
  options.db_path = db;
  options.bind = "tcp://127.0.0.1:0";
  auto m = master::Master::Create(options);
  if (!m.ok()) {
    std::fprintf(stderr, "master: %s\n", m.error().message.c_str());
    return 1;
  }
  auto setup = LoadSetup({});
  if (!setup.ok()) return 1;
  setup->set_name("capacity");
  for (const std::string& o : std::vector<std::string>{
           "controller.type=sine", "controller.sine.harmonics=1", "task.type=sphere",
           "evolution.population=" + std::to_string(population),
           "evolution.selection=" + std::to_string(selection),
           "evolution.max_generations=100000000"}) {
    if (Status s = ApplyOverride(*setup, o); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.error().message.c_str());
      return 1;
    }
  }
  if (auto id = (*m)->AddRun(*setup); !id.ok()) {
    std::fprintf(stderr, "%s\n", id.error().message.c_str());
    return 1;
  }
  const std::string endpoint = (*m)->endpoint();
  Status served;
  std::thread master_thread([&] { served = (*m)->Run(); });

  std::atomic<bool> stop{false};
  std::atomic<uint64_t> acks{0};
  std::vector<std::thread> groups;
  for (int t = 0; t < threads; ++t) {
    const int n = clients / threads + (t < clients % threads ? 1 : 0);
    groups.emplace_back(ClientGroup, endpoint, n, credit, std::ref(stop), std::ref(acks));
  }
  // Warm up, then measure durable evaluations over the window.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const uint64_t e0 = DurableEvaluations(db, "capacity"), a0 = acks.load();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const uint64_t e1 = DurableEvaluations(db, "capacity"), a1 = acks.load();
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  stop.store(true);
  for (auto& g : groups) g.join();
  (*m)->RequestStop();
  master_thread.join();
  if (!served.ok()) {
    std::fprintf(stderr, "master: %s\n", served.error().message.c_str());
    return 1;
  }
  const double rate = (e1 - e0) / dt;
  std::printf(
      "capacity: population %u selection %u, %d clients on %d threads, credit %u: "
      "%.0f durable evaluations/s (%.0f acks/s) over %.1f s; goal 20000: %.2fx\n",
      population, selection, clients, threads, credit, rate, (a1 - a0) / dt, dt, rate / 20000);
  return 0;
}

pid_t Spawn(const std::vector<std::string>& argv) {
  const pid_t pid = fork();
  if (pid == 0) {
    int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

void Stop(pid_t pid) {
  kill(pid, SIGTERM);
  int status;
  waitpid(pid, &status, 0);
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double one = 0;
  in >> one;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", one);
  return buf;
}

// One master and one run; worker "b" is attached and detached so that 1-worker and 2-worker
// windows alternate: drift in the machine's load hits both counts alike.
int Scaling(const fs::path& dir, const std::string& bin, int rounds, double window,
            double episode_seconds) {
  const std::string db = (dir / "scaling.db").string();
  const std::string setup = (dir / "scaling.pbtxt").string();
  std::ofstream(setup) << "name: \"scaling\"\nseed: 3\nsimulation { step_seconds: 0.01 }\n"
                          "controller { type: \"sine\" sine { harmonics: 1 symmetric: true } }\n"
                          "task { type: \"forward\" episode_seconds: "
                       << episode_seconds
                       << " init_seconds: 1 }\n"
                          "evolution { population: 50 selection: 10 max_generations: 1000000 "
                          "init { type: GAUSSIAN sigma: 0.1 } }\n";
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(47000 + getpid() % 1000);
  const pid_t master =
      Spawn({bin + "/evo-master", "--db", db, "--setup", setup, "--bind", endpoint});
  auto worker = [&](const char* name) {
    return Spawn({bin + "/evo-worker", "--master", endpoint, "--jobs", "1", "--name", name});
  };
  auto measure = [&] {
    std::this_thread::sleep_for(std::chrono::seconds(1));  // attach, load the robot
    const uint64_t e0 = DurableEvaluations(db, "scaling");
    const auto t0 = Clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(window));
    const uint64_t e1 = DurableEvaluations(db, "scaling");
    return (e1 - e0) / std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const std::string load_before = LoadAverage();
  const pid_t a = worker("a");
  double one = 0, two = 0;
  for (int r = 0; r < rounds; ++r) {
    one += measure();
    const pid_t b = worker("b");
    two += measure();
    Stop(b);
  }
  Stop(a);
  Stop(master);
  one /= rounds;
  two /= rounds;
  std::printf(
      "scaling: physics episodes of %.1f s (+1 s init), %d alternating rounds of %.0f s: "
      "1 worker %.2f evals/s, 2 workers %.2f evals/s: %.2fx (goal 1.9x); "
      "%u cores, load average %s before, %s after\n",
      episode_seconds, rounds, window, one, two, one > 0 ? two / one : 0.0,
      std::thread::hardware_concurrency(), load_before.c_str(), LoadAverage().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"master_bench: master capacity and worker scaling, measured in one run"};
  int clients = 32, threads = 2;
  uint32_t credit = 16, population = 1000, selection = 100;
  double seconds = 5, scaling_seconds = 5, episode_seconds = 3;
  int rounds = 3;
  bool capacity = true, scaling = true;
  app.add_option("--clients", clients, "In-process clients")->capture_default_str();
  app.add_option("--client-threads", threads, "Threads the clients share")->capture_default_str();
  app.add_option("--credit", credit, "Items each client may hold")->capture_default_str();
  app.add_option("--population", population)->capture_default_str();
  app.add_option("--selection", selection)->capture_default_str();
  app.add_option("--seconds", seconds, "Measured window of the capacity test")
      ->capture_default_str();
  app.add_option("--scaling-seconds", scaling_seconds, "Measured window per worker count")
      ->capture_default_str();
  app.add_option("--rounds", rounds, "Alternating 1-worker/2-worker rounds")->capture_default_str();
  app.add_option("--episode-seconds", episode_seconds, "Simulated seconds per physics episode")
      ->capture_default_str();
  app.add_flag("!--no-capacity", capacity, "Skip the capacity test");
  app.add_flag("!--no-scaling", scaling, "Skip the 1-vs-2-workers test");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);

  const fs::path dir = fs::temp_directory_path() / ("master_bench_" + std::to_string(getpid()));
  fs::create_directories(dir);
  int rc = 0;
  if (capacity) rc |= Capacity(dir, clients, threads, credit, population, selection, seconds);
  if (scaling) {
    const std::string bin = fs::read_symlink("/proc/self/exe").parent_path().string();
    rc |= Scaling(dir, bin, rounds, scaling_seconds, episode_seconds);
  }
  fs::remove_all(dir);
  return rc;
}
