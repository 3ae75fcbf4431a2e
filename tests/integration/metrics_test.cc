// `evo-master --metrics 127.0.0.1:PORT`: a real master and worker, scraped over HTTP like
// Prometheus does; the numbers agree with the database and the format parses.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <httplib.h>
#include <zmq.hpp>

#include "common/json_io.h"
#include "proto/protocol.pb.h"
#include "tests/integration/process.h"

namespace simloid::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kBin = SIMLOID_BIN_DIR;

const char* const kSetup = R"(name: "metrics-it"
seed: 5
controller { type: "sine" sine { harmonics: 1 symmetric: true } }
task { type: "rastrigin" }
evolution { population: 8 selection: 2 max_generations: 3 padding: CROSSOVER }
)";

// sample name with labels -> value, and the names that have # HELP and # TYPE lines.
struct Scrape {
  std::map<std::string, double> samples;
  std::map<std::string, std::string> types;
  std::vector<std::string> bad_lines;
};

Scrape Parse(const std::string& text) {
  static const std::regex sample(
      R"(^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([a-zA-Z_][a-zA-Z0-9_]*="([^"\\]|\\.)*",?)*\})? ([-+0-9.eE]+|NaN|[+-]Inf)$)");
  static const std::regex type(R"(^# TYPE ([a-zA-Z_:][a-zA-Z0-9_:]*) (counter|gauge|histogram)$)");
  Scrape s;
  std::istringstream in(text);
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (line.rfind("# HELP ", 0) == 0) continue;
    if (std::regex_match(line, m, type)) {
      s.types[m[1]] = m[2];
      continue;
    }
    if (!std::regex_match(line, m, sample)) {
      s.bad_lines.push_back(line);
      continue;
    }
    const size_t space = line.rfind(' ');
    s.samples[line.substr(0, space)] = std::stod(line.substr(space + 1));
  }
  return s;
}

TEST(MetricsIT, ScrapedNumbersAgreeWithTheRun) {
  const fs::path dir = fs::temp_directory_path() / ("simloid_metrics_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db = (dir / "evo.db").string(), setup = (dir / "setup.pbtxt").string();
  std::ofstream(setup) << kSetup;
  const int port = FreePort();
  const std::string endpoint_file = (dir / "endpoint").string();
  Process master({kBin + "/evo-master", "--db", db, "--setup", setup, "--bind", "tcp://127.0.0.1:0",
                  "--endpoint-file", endpoint_file, "--metrics",
                  "127.0.0.1:" + std::to_string(port), "--local-workers", "1"},
                 (dir / "master").string());
  const std::string endpoint = WaitForEndpoint(endpoint_file, master);
  ASSERT_FALSE(endpoint.empty()) << master.Stderr();

  // A result for an item this session does not hold (a generation that does not exist).
  {
    zmq::context_t ctx(1);
    zmq::socket_t s(ctx, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 2000);
    s.connect(endpoint);
    wire::Envelope hello;
    hello.set_version(1);
    hello.mutable_hello()->set_name("stranger");
    s.send(zmq::buffer(hello.SerializeAsString()), zmq::send_flags::none);
    wire::Envelope e;
    e.set_version(1);
    e.mutable_result()->mutable_key()->set_run(1);
    e.mutable_result()->mutable_key()->set_generation(999);
    e.mutable_result()->set_fitness(1);
    s.send(zmq::buffer(e.SerializeAsString()), zmq::send_flags::none);
  }

  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(5, 0);
  client.set_read_timeout(5, 0);
  Scrape s;
  // Until the run has finished (bounded).
  for (auto deadline = std::chrono::steady_clock::now() + 60s;
       std::chrono::steady_clock::now() < deadline; std::this_thread::sleep_for(100ms)) {
    auto res = client.Get("/metrics");
    ASSERT_TRUE(res) << "no answer on 127.0.0.1:" << port << "\n" << master.Stderr();
    ASSERT_EQ(res->status, 200);
    EXPECT_NE(res->get_header_value("Content-Type").find("text/plain"), std::string::npos);
    s = Parse(res->body);
    if (s.samples.count(R"(simloid_run_generation{run="1",name="metrics-it",state="finished"})") &&
        s.samples.count(R"(simloid_results_rejected_total{reason="not_leased"})") &&
        // The stranger never says Goodbye: it counts as connected until its liveness expires.
        s.samples["simloid_workers_connected"] == 1)
      break;
  }
  EXPECT_TRUE(s.bad_lines.empty()) << s.bad_lines.front();
  ASSERT_TRUE(
      s.samples.count(R"(simloid_run_generation{run="1",name="metrics-it",state="finished"})"))
      << master.Stderr();

  const Output status =
      RunCommand({kBin + "/evo-ctl", "--db", db, "status", "--json"}, (dir / "status").string());
  auto doc = ParseJson(status.out);
  ASSERT_TRUE(doc.ok()) << status.out;
  const Json& run = doc->at("runs").at(0);
  EXPECT_EQ(s.samples["simloid_evaluations_total"], run.at("evaluations").get<double>());
  EXPECT_EQ(s.samples[R"(simloid_run_best_fitness{run="1",name="metrics-it"})"],
            run.at("best_fitness").get<double>());
  EXPECT_EQ(s.samples[R"(simloid_results_rejected_total{reason="not_leased"})"], 1);
  EXPECT_EQ(s.samples["simloid_workers_connected"], 1);
  EXPECT_EQ(s.samples["simloid_leases_in_flight"], 0);
  EXPECT_EQ(s.samples["simloid_queue_depth"], 0);
  EXPECT_EQ(s.samples["simloid_leases_expired_total"], 0);

  // The histogram: cumulative buckets, +Inf equal to the count, at least one commit per
  // generation.
  const double count = s.samples["simloid_store_commit_seconds_count"];
  EXPECT_GE(count, 3);
  EXPECT_EQ(s.samples[R"(simloid_store_commit_seconds_bucket{le="+Inf"})"], count);
  EXPECT_LE(s.samples[R"(simloid_store_commit_seconds_bucket{le="0.001"})"],
            s.samples[R"(simloid_store_commit_seconds_bucket{le="0.01"})"]);
  for (const auto& [name, value] : s.samples) {
    if (name.rfind("simloid_store_commit_seconds_bucket", 0) == 0) {
      EXPECT_LE(value, count) << name;
    }
  }
  EXPECT_GT(s.samples["simloid_store_commit_seconds_sum"], 0);
  for (const char* name :
       {"simloid_evaluations_total", "simloid_results_rejected_total", "simloid_leases_in_flight",
        "simloid_leases_expired_total", "simloid_workers_connected", "simloid_queue_depth",
        "simloid_run_generation", "simloid_run_best_fitness"})
    EXPECT_TRUE(s.types.count(name)) << name;
  EXPECT_EQ(s.types["simloid_store_commit_seconds"], "histogram");
  EXPECT_EQ(s.types["simloid_evaluations_total"], "counter");

  auto health = client.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);

  master.Signal(SIGTERM);
  EXPECT_EQ(master.Wait(20s), std::optional<int>(0)) << master.Stderr();
}

TEST(MetricsIT, BadAddressIsRefused) {
  const fs::path dir =
      fs::temp_directory_path() / ("simloid_metrics_bad_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const Output r =
      RunCommand({kBin + "/evo-master", "--db", (dir / "x.db").string(), "--metrics", "127.0.0.1"},
                 (dir / "master").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("expected HOST:PORT"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace simloid::testing
