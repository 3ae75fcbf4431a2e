// evo-master: holds the evolution runs in one SQLite file and serves their individuals to
// evo-workers over ZeroMQ (proto/PROTOCOL.md, master/store/SCHEMA.md).
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <memory>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "common/setup_cli.h"
#include "common/setup_loader.h"
#include "master/broker/local_workers.h"
#include "master/broker/master.h"
#include "master/web/server.h"
#include "simloid/build_info.h"

namespace {

// Read by the signal handler: only a lock-free atomic may be touched there. The Master it
// points to outlives every store (main returns only after setting it back to nullptr), and
// RequestStop() itself only stores an atomic flag.
std::atomic<simloid::master::Master*> g_master{nullptr};
static_assert(std::atomic<simloid::master::Master*>::is_always_lock_free);

void OnSignal(int) {
  if (simloid::master::Master* m = g_master.load()) m->RequestStop();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "evo-master: evolution runs in one SQLite file, served to evo-workers over ZeroMQ.\n"
      "With --setup it adds a new run (or resumes the unfinished run of that name and setup);\n"
      "without, it resumes every unfinished run in --db."};
  app.set_version_flag("--version", std::string("evo-master ") + simloid::build::kBuildId);
  simloid::master::MasterOptions options;
  simloid::SetupCli setup_cli;
  int local_workers = 0;
  std::string endpoint_file;
  std::string http;
  app.add_option("--db", options.db_path, "The evolution database (created if missing)")
      ->required();
  simloid::AddSetupOptions(app, setup_cli, /*required=*/false);
  app.add_option(
         "--bind", options.bind,
         "Where workers connect (a cluster: tcp://*:5555 with --keys; port 0 = any free port)")
      ->capture_default_str();
  app.add_option("--keys", options.keys_dir,
                 "CURVE keys (evo-ctl keygen --out DIR): serve only clients whose public key is "
                 "in DIR/workers/ or DIR/operators/; control only from operators");
  app.add_flag("--insecure", options.insecure,
               "Allow --bind on a non-loopback address without --keys (a trusted network only)");
  std::string metrics_address;
  app.add_option("--metrics", metrics_address,
                 "Serve Prometheus metrics on http://HOST:PORT/metrics (e.g. 127.0.0.1:9464)");
  app.add_option("--local-workers", local_workers,
                 "Also start this many evo-worker processes on this machine")
      ->check(CLI::Range(0, 4096));
  app.add_flag("--exit-when-done", options.exit_when_done,
               "Exit 0 once every run has ended, printing the best results");
  app.add_option("--endpoint-file", endpoint_file,
                 "Write the bound endpoint (tcp://HOST:PORT) to this file once listening");
  app.add_option("--http", http,
                 "Also serve the web view (same pages as evo-ctl serve, live) on HOST:PORT, "
                 "e.g. 127.0.0.1:8080");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("evo-master"));
  spdlog::set_pattern("%H:%M:%S.%e %^%l%$ %v");

  if (!setup_cli.overrides.empty() && setup_cli.path.empty() && !setup_cli.dump) {
    // Without --setup the master resumes the runs in --db; an override would have nothing to
    // apply to, and ignoring it would leave the operator believing it took effect.
    std::fprintf(stderr,
                 "evo-master: --set overrides the setup of a new run and needs --setup FILE; "
                 "to change a running run use `evo-ctl set RUN field=value`\n");
    return 2;
  }
  std::optional<simloid::Setup> setup;
  if (!setup_cli.path.empty() || setup_cli.dump) {
    int code = 0;
    setup = simloid::LoadSetupForCommand(setup_cli, code);
    if (!setup) return code;
  }

  signal(SIGPIPE, SIG_IGN);
  simloid::master::LocalWorkers workers;
  options.on_tick = [&workers] { workers.Supervise(); };
  std::unique_ptr<simloid::metrics::MetricsServer> metrics_server;
  if (!metrics_address.empty()) {
    options.metrics = std::make_shared<simloid::metrics::Metrics>();
    auto server = simloid::metrics::MetricsServer::Start(metrics_address, options.metrics);
    if (!server.ok()) {
      std::fprintf(stderr, "evo-master: %s\n", server.error().message.c_str());
      return 2;
    }
    metrics_server = std::move(*server);
    spdlog::info("metrics on http://{}/metrics", metrics_server->address());
  }
  auto master = simloid::master::Master::Create(options);
  if (!master.ok()) {
    std::fprintf(stderr, "evo-master: %s\n", master.error().message.c_str());
    return 2;
  }
  if (setup) {
    auto added = (*master)->AddOrResumeRun(*setup);
    if (!added.ok()) {
      std::fprintf(stderr, "evo-master: cannot add the run: %s\n", added.error().message.c_str());
      return 2;
    }
    if (added->finished) {
      spdlog::info(
          "run {} '{}' from this setup finished already in {}: not running it again "
          "(it would repeat its results; --set name=NEW runs a copy)",
          added->id, setup->name().empty() ? "run" : setup->name(), options.db_path);
    } else if (added->resumed) {
      spdlog::info("run {} '{}' from this setup is already in {}: resuming it, not adding another",
                   added->id, setup->name().empty() ? "run" : setup->name(), options.db_path);
    } else {
      for (const std::string& advice : simloid::SetupAdvisories(*setup))
        spdlog::warn("run {}: {}", added->id, advice);
    }
  } else if ((*master)->AllDone()) {
    spdlog::info("no unfinished run in {}", options.db_path);
  }
  g_master.store(master->get());
  struct sigaction sa = {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const std::string& endpoint = (*master)->endpoint();
  spdlog::info("listening on {} ({})", endpoint, simloid::build::kBuildId);
  if (!endpoint_file.empty()) {
    // Written whole, then renamed, so a reader never sees half an endpoint.
    const std::string tmp = endpoint_file + ".tmp";
    std::ofstream(tmp) << endpoint << "\n";
    std::rename(tmp.c_str(), endpoint_file.c_str());
  }
  // The view reads the file through its own read-only connections, never the master's state.
  std::unique_ptr<simloid::web::Server> web;
  if (!http.empty()) {
    simloid::web::ServerOptions so;
    so.db_path = options.db_path;
    so.http = http;
    so.live = true;
    auto worker = simloid::web::WorkerNextToSelf();
    so.replay.worker_path = worker.ok() ? *worker : "evo-worker";
    so.replay.cache_dir = simloid::web::DefaultReplayCacheDir();
    auto started = simloid::web::Server::Start(so);
    if (!started.ok()) {
      std::fprintf(stderr, "evo-master: %s\n", started.error().message.c_str());
      return 2;
    }
    web = std::move(*started);
    spdlog::info("web view on {}/", web->url());
  }
  if (local_workers > 0) {
    if (simloid::Status s = workers.Start(local_workers, endpoint, options.keys_dir); !s.ok()) {
      std::fprintf(stderr, "evo-master: %s\n", s.error().message.c_str());
      return 2;
    }
  }

  simloid::Status status = (*master)->Run();
  g_master.store(nullptr);
  workers.Stop();
  if (web) web->Stop();
  std::fputs((*master)->Summary().c_str(), stdout);
  if (!status.ok()) {
    std::fprintf(stderr, "evo-master: %s\n", status.error().message.c_str());
    return 1;
  }
  return 0;
}
