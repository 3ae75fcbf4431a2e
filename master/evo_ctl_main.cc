// evo-ctl: status, control and results of evolution runs, from the database (read-only, never
// in the master's way) or from a running master's socket. Only the master writes the file, so
// pause/resume/stop always go to the master: given --db, evo-ctl finds the master's endpoint in
// the file (meta.endpoint).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include <CLI/CLI.hpp>
#include <zmq.hpp>

#include "common/auth/keys.h"
#include "common/genome_file.h"
#include "common/json_io.h"
#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "common/wire.h"
#include "master/broker/status.h"
#include "master/store/store.h"
#include "master/web/commands.h"
#include "simloid/build_info.h"

namespace {

using namespace simloid;

struct Options {
  std::string master, db;
  double timeout_seconds = 5;
  bool json = false, csv = false, summary = false;
  std::string run, out;
  bool mean = false;                   // best --mean
  std::optional<uint64_t> generation;  // best --generation
  std::vector<std::string> assignments;
  std::string keys_dir, server_key, key;                  // CURVE (common/auth/keys.h)
  std::vector<std::string> worker_names, operator_names;  // keygen
};

using web::Fail;

Result<std::unique_ptr<store::Store>> OpenDb(const Options& o) {
  if (o.db.empty()) {
    return MakeError(o.master.empty() ? "give --db FILE (or --master tcp://HOST:PORT)"
                                      : "this command reads the database: give --db FILE");
  }
  return store::Store::Open(o.db, store::Store::Mode::kReadOnly);
}

// One control request to the master, one reply, bounded in time.
Result<wire::ControlReply> Ask(const Options& o, const std::string& endpoint,
                               wire::ControlRequest request) {
  const double timeout_seconds = o.timeout_seconds;
  zmq::context_t ctx(1);
  zmq::socket_t sock(ctx, zmq::socket_type::dealer);
  sock.set(zmq::sockopt::linger, 0);
  sock.set(zmq::sockopt::maxmsgsize, net::kTransportMaxMessageBytes);
  auto keys = auth::LoadClientKeys(o.keys_dir, o.server_key, o.key, "operator");
  if (!keys.ok()) return keys.error();
  if (*keys) {
    sock.set(zmq::sockopt::curve_serverkey, (*keys)->server_public_z85);
    sock.set(zmq::sockopt::curve_publickey, (*keys)->own.public_z85);
    sock.set(zmq::sockopt::curve_secretkey, (*keys)->own.secret_z85);
  }
  try {
    sock.connect(endpoint);
  } catch (const zmq::error_t& e) {
    return MakeError("cannot connect to " + endpoint + ": " + e.what());
  }
  request.set_id(
      static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
  wire::Envelope e;
  *e.mutable_control_request() = request;
  const std::string bytes = net::Encode(e);
  sock.send(zmq::buffer(bytes), zmq::send_flags::none);
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_seconds));
  while (std::chrono::steady_clock::now() < deadline) {
    zmq::pollitem_t items[] = {{sock.handle(), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, 1, std::chrono::milliseconds(100));
    if (!(items[0].revents & ZMQ_POLLIN)) continue;
    zmq::message_t msg;
    if (!sock.recv(msg, zmq::recv_flags::dontwait)) continue;
    auto reply = net::Decode(msg.data(), msg.size());
    if (!reply.ok() || !reply->has_control_reply() || reply->control_reply().id() != request.id())
      continue;  // heartbeats or rehello are not for us
    return reply->control_reply();
  }
  return MakeError("no reply from a master at " + endpoint + " within " +
                   std::to_string(static_cast<int>(timeout_seconds)) + " s" +
                   (*keys ? " (a master that does not admit this key never answers)"
                          : " (a master started with --keys answers only clients with keys)"));
}

Result<std::string> MasterEndpoint(const Options& o) {
  if (!o.master.empty()) return o.master;
  auto db = OpenDb(o);
  if (!db.ok()) return db.error();
  auto endpoint = (*db)->GetMeta("endpoint");
  if (!endpoint.ok()) return endpoint.error();
  if (!endpoint->has_value())
    return MakeError(o.db + ": no master has served this file yet; start evo-master --db " + o.db);
  return **endpoint;
}

int StatusCommand(const Options& o) {
  Json doc;
  if (!o.master.empty()) {
    wire::ControlRequest req;
    req.set_command(wire::ControlRequest::STATUS);
    auto reply = Ask(o, o.master, req);
    if (!reply.ok()) return Fail(reply.error().message);
    auto parsed = ParseJson(reply->json());
    if (!parsed.ok()) return Fail("bad status from master: " + parsed.error().message);
    doc = std::move(*parsed);
  } else {
    auto db = OpenDb(o);
    if (!db.ok()) return Fail(db.error().message, 2);
    auto status = master::StatusFromStore(**db);
    if (!status.ok()) return Fail(status.error().message);
    doc = std::move(*status);
  }
  if (!o.run.empty()) {
    // One run's line, for people and for scripts that would otherwise each filter the list.
    Json only = Json::array();
    std::string names;
    for (const Json& run : doc["runs"]) {
      const std::string name = run.value("name", "");
      const std::string id = run.contains("id") ? run["id"].dump() : "";
      if (name == o.run || id == o.run) only.push_back(run);
      names += (names.empty() ? "" : ", ") + name;
    }
    if (only.empty()) {
      const std::string source = o.master.empty() ? o.db : "the master at " + o.master;
      return Fail(source + " holds no run '" + o.run + "' (" +
                      (names.empty() ? "it holds none" : "runs: " + names) + ")",
                  2);
    }
    doc["runs"] = std::move(only);
  }
  std::cout << (o.json ? DumpJson(doc) + "\n" : master::FormatStatus(doc));
  return 0;
}

int Control(const Options& o, wire::ControlRequest::Command command) {
  auto endpoint = MasterEndpoint(o);
  if (!endpoint.ok()) return Fail(endpoint.error().message);
  wire::ControlRequest req;
  req.set_command(command);
  req.set_run(o.run);
  for (const std::string& a : o.assignments) req.add_assignments(a);
  auto reply = Ask(o, *endpoint, req);
  if (!reply.ok()) {
    return Fail(reply.error().message +
                " (only a running evo-master changes runs: start it on the file first)");
  }
  if (!reply->ok()) return Fail(reply->error(), 2);
  if (!reply->summary().empty()) std::cout << reply->summary() << '\n';
  return 0;
}

// best and history read the same document from a running master (--master) or from the file.
Result<Json> RunDocument(const Options& o, wire::ControlRequest::Command command) {
  if (!o.master.empty()) {
    wire::ControlRequest req;
    req.set_command(command);
    req.set_run(o.run);
    req.set_mean(o.mean);
    if (o.generation) req.set_generation(*o.generation);
    auto reply = Ask(o, o.master, req);
    if (!reply.ok()) return reply.error();
    if (!reply->ok()) return MakeError(reply->error());
    auto parsed = ParseJson(reply->json());
    if (!parsed.ok())
      return MakeError("bad reply from " + o.master + ": " + parsed.error().message);
    return parsed;
  }
  auto db = OpenDb(o);
  if (!db.ok()) return db.error();
  return command == wire::ControlRequest::BEST
             ? master::BestDocument(**db, o.run, {o.mean, o.generation})
             : master::HistoryDocument(**db, o.run);
}

int Best(const Options& o) {
  auto doc = RunDocument(o, wire::ControlRequest::BEST);
  if (!doc.ok()) return Fail(doc.error().message, 2);
  const Json* genes = Member(*doc, "genome");
  const Json* fitness = Member(*doc, "fitness");
  if (!genes || !genes->is_array() || (!o.mean && (!fitness || !fitness->is_number())))
    return Fail("best: reply without fitness and genome");
  std::vector<double> genome;
  for (const Json& g : *genes) {
    if (!g.is_number()) return Fail("best: a gene is not a number");
    genome.push_back(g.get<double>());
  }
  auto text = [&](const char* key) {
    const Json* v = Member(*doc, key);
    return v && v->is_string() ? v->get<std::string>() : std::string();
  };
  auto count = [&](const char* key) {
    const Json* v = Member(*doc, key);
    return v && v->is_number() ? v->get<unsigned long long>() : 0ULL;
  };
  char summary[512];
  if (o.mean) {
    const Json* sigma = Member(*doc, "sigma");
    std::snprintf(summary, sizeof summary,
                  "run %llu '%s' CMA-ES mean that generation %llu was sampled around (sigma "
                  "%.6g); the run never played it: evo-worker eval does",
                  count("run_id"), text("run").c_str(), count("generation"),
                  sigma && sigma->is_number() ? sigma->get<double>() : 0.0);
  } else {
    std::snprintf(summary, sizeof summary,
                  "run %llu '%s' generation %llu index %llu fitness %.17g episode seed %s",
                  count("run_id"), text("run").c_str(), count("generation"), count("index"),
                  fitness->get<double>(), text("episode_seed").c_str());
  }
  const Json* noisy = Member(*doc, "noisy_fitness");
  const bool luckiest_draw = !o.mean && noisy && noisy->is_boolean() && noisy->get<bool>();
  if (luckiest_draw) {
    const size_t used = std::strlen(summary);
    std::snprintf(summary + used, sizeof summary - used,
                  "; scored in worlds drawn anew each generation, so the luckiest draw");
    std::fprintf(stderr,
                 "note: run '%s' draws new worlds each generation (evolution.randomize_episodes), "
                 "so its best is the luckiest draw over them, not what it walks. Before deploying, "
                 "play the candidates in worlds of their own: scripts/pick-gait --db DB --run %s "
                 "--setup SETUP (or best --mean, CMA-ES's own estimate).\n",
                 text("run").c_str(), text("run").c_str());
  }
  if (!o.out.empty()) {
    if (simloid::Status s = WriteGenomeFile(o.out, genome, summary); !s.ok())
      return Fail(s.error().message);
  }
  if (o.json) {
    std::cout << DumpJson(*doc) << "\n";
  } else {
    std::printf("%s\n", summary);
    if (o.out.empty()) std::cout << FormatGenome(genome);
  }
  return 0;
}

int History(const Options& o) {
  auto doc = RunDocument(o, wire::ControlRequest::HISTORY);
  if (!doc.ok()) return Fail(doc.error().message, 2);
  const Json* rows = Member(*doc, "generations");
  if (!rows || !rows->is_array()) return Fail("history: reply without generations");
  if (o.json) {
    std::cout << DumpJson(*doc) << "\n";
    return 0;
  }
  if (o.summary) {
    std::cout << master::FormatHistorySummary(*doc);
    return 0;
  }
  auto cell = [](const Json& row, const char* key) {
    const Json* v = Member(row, key);
    if (!v || !v->is_number()) return std::string();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v->get<double>());
    return std::string(buf);
  };
  // sigma: CMA-ES's step size the generation was sampled with; empty for the GA.
  std::printf("generation,best,mean,min,sigma,evaluations\n");
  for (const Json& row : *rows) {
    std::printf("%s,%s,%s,%s,%s,%s\n", cell(row, "generation").c_str(), cell(row, "best").c_str(),
                cell(row, "mean").c_str(), cell(row, "min").c_str(), cell(row, "sigma").c_str(),
                cell(row, "evaluations").c_str());
  }
  return 0;
}

// The master's key directory (common/auth/keys.h): the server pair once, then one pair per
// named worker and operator. Existing files are never overwritten, so keygen also adds keys.
int Keygen(Options o) {
  namespace fs = std::filesystem;
  const fs::path dir(o.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Fail(o.out + ": cannot create: " + ec.message(), 2);
  auto make = [&](const fs::path& pub_dir, const std::string& name) -> simloid::Status {
    auto pair = auth::GenerateKeyPair();
    if (!pair.ok()) return pair.error();
    if (simloid::Status s = auth::WriteKeyPair(dir, name, *pair); !s.ok()) return s;
    if (pub_dir != dir) return auth::WritePublicKey(pub_dir, name, pair->public_z85);
    return simloid::Status::Ok();
  };
  if (!fs::exists(dir / "server.key_secret")) {
    if (simloid::Status s = make(dir, "server"); !s.ok()) return Fail(s.error().message, 2);
    std::printf("%s: the master's pair (server.key_secret stays with evo-master)\n",
                (dir / "server.key").c_str());
    if (o.worker_names.empty() && o.operator_names.empty()) {
      o.worker_names = {"worker"};
      o.operator_names = {"operator"};
    }
  } else if (o.worker_names.empty() && o.operator_names.empty()) {
    return Fail(o.out +
                    " has its server keys already: name the keys to add with --worker NAME "
                    "or --operator NAME",
                2);
  }
  for (const auto& [names, sub] :
       {std::pair{&o.worker_names, "workers"}, std::pair{&o.operator_names, "operators"}}) {
    for (const std::string& name : *names) {
      if (name.empty() || name == "server" || name.find_first_of("/\\. ") != std::string::npos)
        return Fail("keygen: key name '" + name + "': expected letters, digits, - or _", 2);
      if (simloid::Status s = make(dir / sub, name); !s.ok()) return Fail(s.error().message, 2);
      std::printf("%s: admitted as %s; give %s and server.key to that client\n",
                  (dir / sub / (name + ".key")).c_str(),
                  std::string(sub).substr(0, std::string(sub).size() - 1).c_str(),
                  (dir / (name + ".key_secret")).c_str());
    }
  }
  return 0;
}

// The run's setup as stored, with every file it names by hash written beside it under
// files/HEX and the field pointing there, so `evo-worker eval --setup DIR/setup.pbtxt` replays
// the run's episodes on any machine, bit for bit.
int ExportSetup(const Options& o) {
  namespace fs = std::filesystem;
  auto store = OpenDb(o);
  if (!store) return Fail(store.error().message, 2);
  auto run = (*store)->FindRun(o.run);
  if (!run) return Fail(run.error().message, 2);
  auto setup = ParseSetupText(run->setup_text, "run " + std::to_string(run->id));
  if (!setup) return Fail(setup.error().message);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return Fail(o.out + ": cannot create the folder: " + ec.message(), 2);
  auto files = WriteSetupFilesInto(*setup, o.out,
                                   [&](const std::string& hash) { return (*store)->File(hash); });
  if (!files) return Fail(files.error().message);
  const fs::path setup_path = fs::path(o.out) / "setup.pbtxt";
  std::ofstream out(setup_path);
  out << "# run " << run->id << " '" << run->name << "' (setup " << run->setup_hash
      << "), exported by evo-ctl export-setup\n"
      << SetupToText(*setup);
  if (!out) return Fail(setup_path.string() + ": cannot write");
  std::printf("%s (%d files under %s)\n", setup_path.c_str(), *files,
              (fs::path(o.out) / "files").c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"evo-ctl: status, control and results of evo-master runs"};
  app.set_version_flag("--version", std::string("evo-ctl ") + simloid::build::kBuildId);
  app.require_subcommand(1);
  Options o;
  auto* master = app.add_option("--master", o.master, "A running master: tcp://HOST:PORT");
  auto* db = app.add_option("--db", o.db, "The evolution database (read-only)");
  (void)master;
  (void)db;
  app.add_option("--timeout", o.timeout_seconds, "Seconds to wait for the master's reply")
      ->capture_default_str();
  app.add_option("--keys", o.keys_dir,
                 "CURVE keys: DIR/server.key and DIR/operator.key_secret (evo-ctl keygen)");
  app.add_option("--server-key", o.server_key,
                 "The master's public key file (instead of DIR/server.key)");
  app.add_option("--key", o.key,
                 "This operator's key pair file (instead of DIR/operator.key_secret)");

  int code = 0;
  auto* status = app.add_subcommand("status", "Runs, their progress and the attached workers");
  status->add_option("RUN", o.run, "Only this run (name or number); exit 2 if there is none");
  status->add_flag("--json", o.json, "JSON: {runs: [...], workers: [...]}");
  status->callback([&] { code = StatusCommand(o); });

  for (auto [name, command, help] :
       {std::tuple{"pause", wire::ControlRequest::PAUSE, "Stop handing out a run's work"},
        std::tuple{"resume", wire::ControlRequest::RESUME, "Hand out a paused run's work again"},
        std::tuple{"stop", wire::ControlRequest::STOP, "End a run for good"}}) {
    auto* sub = app.add_subcommand(name, help);
    sub->add_option("RUN", o.run, "Run name or number")->required();
    sub->callback([&o, &code, command = command] { code = Control(o, command); });
  }

  auto* set = app.add_subcommand(
      "set", "Change evolution parameters of a running run from its next generation on");
  set->add_option("RUN", o.run, "Run name or number")->required();
  set->add_option("ASSIGNMENTS", o.assignments,
                  "field.path=value, e.g. evolution.gene_mutation_sigma=0.02 (repeatable)")
      ->required();
  set->callback([&] { code = Control(o, wire::ControlRequest::SET); });

  auto* best = app.add_subcommand("best", "The best individual of a run");
  best->add_option("RUN", o.run, "Run name or number")->required();
  best->add_flag("--json", o.json, "JSON: {fitness, genome, generation, index}");
  best->add_option("--generation", o.generation,
                   "The best of this completed generation (with --mean: the mean it was sampled "
                   "around)");
  best->add_flag("--mean", o.mean,
                 "CMA-ES: the distribution's mean instead of the best individual; under a noisy "
                 "fitness (randomized worlds) the better estimate of a robust genome");
  best->add_option("--out", o.out, "Write the genome file that `evo-worker eval --genome` reads");
  best->callback([&] { code = Best(o); });

  auto* history = app.add_subcommand("history", "Best, mean and min fitness per generation");
  history->add_option("RUN", o.run, "Run name or number")->required();
  history->add_flag("--csv", o.csv,
                    "CSV with header generation,best,mean,min,sigma,evaluations (the default)");
  history->add_flag("--json", o.json,
                    "JSON: {run, run_id, generations: [{generation, best, mean, min, sigma, "
                    "evaluations}]}");
  history->add_flag("--summary", o.summary,
                    "A few lines for people: a sparkline of the best fitness and a short table");
  history->callback([&] { code = History(o); });

  // The viewers (master/web): read the file only.
  web::ServeOptions serve_options;
  auto* serve =
      app.add_subcommand("serve", "Web view of the runs in --db (read-only; GET pages only)");
  serve->add_option("--http", serve_options.http, "HOST:PORT to listen on (port 0 = any free port)")
      ->capture_default_str();
  serve->add_option("--url-file", serve_options.url_file,
                    "Write http://HOST:PORT here once listening");
  serve->add_option("--replay-cache", serve_options.cache_dir,
                    "Folder for replays made by evo-worker (default ~/.cache/simloid/replays)");
  serve
      ->add_option("--replay-wall-limit", serve_options.replay_wall_limit_seconds,
                   "Seconds one replay may take before evo-worker is killed")
      ->capture_default_str();
  serve->callback([&] {
    serve_options.db = o.db;
    code = web::Serve(serve_options);
  });

  web::ReportOptions report_options;
  auto* report =
      app.add_subcommand("report", "A self-contained HTML report of a run (opens from disk)");
  report->add_option("RUN", report_options.run, "Run name or number")->required();
  report->add_option("--out", report_options.out, "Folder to write index.html and its files into")
      ->required();
  report->add_option("--replay-cache", report_options.cache_dir,
                     "Folder for replays made by evo-worker");
  report->callback([&] {
    report_options.db = o.db;
    code = web::Report(report_options);
  });

  std::string svg_path;
  bool log_x = false;
  auto* plot = app.add_subcommand("plot", "The fitness history of a run as an SVG file");
  plot->add_option("RUN", o.run, "Run name or number")->required();
  plot->add_option("--svg", svg_path, "SVG file to write")->required();
  plot->add_flag("--log-x", log_x, "Generations on a log scale");
  plot->callback([&] { code = web::Plot(o.db, o.run, svg_path, log_x); });
  auto* keygen = app.add_subcommand(
      "keygen",
      "Make CURVE keys for evo-master --keys DIR: the master's pair, and one pair per "
      "worker and operator");
  keygen->add_option("--out", o.out, "The key directory (created if missing)")->required();
  keygen->add_option("--worker", o.worker_names,
                     "Add a worker key of this name (repeatable; a new DIR gets 'worker')");
  keygen->add_option("--operator", o.operator_names,
                     "Add an operator key of this name (repeatable; a new DIR gets 'operator')");
  keygen->callback([&] { code = Keygen(o); });
  auto* export_setup = app.add_subcommand(
      "export-setup", "Write a run's setup and the files it names into a folder");
  export_setup->add_option("RUN", o.run, "Run name or number")->required();
  export_setup->add_option("--out", o.out, "Folder for setup.pbtxt and files/")->required();
  export_setup->callback([&] { code = ExportSetup(o); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    // A last guard: no input may end evo-ctl with an abort and a core instead of a message.
    return Fail(std::string("unexpected error: ") + e.what());
  }
  return code;
}
