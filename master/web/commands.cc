#include "master/web/commands.h"

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/genome_file.h"
#include "common/setup_files.h"
#include "common/setup_loader.h"
#include "master/store/store.h"
#include "master/web/pages.h"
#include "master/web/replay_service.h"
#include "master/web/server.h"
#include "viewer/viewer.h"

namespace simloid::web {

namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

Status WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return MakeError(path + ": cannot write");
  return Status::Ok();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ReplayServiceOptions ReplayOptions(const std::string& cache_dir, double wall_limit) {
  ReplayServiceOptions o;
  auto worker = WorkerNextToSelf();
  o.worker_path = worker.ok() ? *worker : "evo-worker";
  o.cache_dir = cache_dir.empty() ? DefaultReplayCacheDir() : cache_dir;
  o.wall_limit_seconds = wall_limit;
  return o;
}

}  // namespace

int Fail(const std::string& message, int code) {
  std::fprintf(stderr, "evo-ctl: %s\n", message.c_str());
  return code;
}

int Serve(const ServeOptions& options) {
  if (options.db.empty()) return Fail("serve reads the database: give --db FILE", 2);
  std::error_code ec;
  if (!fs::exists(options.db, ec)) return Fail(options.db + ": no such file", 2);
  // A damaged file is served as error pages (and may be replaced while we run), not refused.
  if (auto probe = store::Store::Open(options.db, store::Store::Mode::kReadOnly); !probe.ok())
    std::fprintf(stderr, "evo-ctl: %s (pages show this until the file is readable)\n",
                 probe.error().message.c_str());
  ServerOptions so;
  so.db_path = options.db;
  so.http = options.http;
  so.replay = ReplayOptions(options.cache_dir, options.replay_wall_limit_seconds);
  auto server = Server::Start(so);
  if (!server.ok()) return Fail(server.error().message, 2);
  std::printf("serving %s/ (read-only view of %s; Ctrl-C stops)\n", (*server)->url().c_str(),
              options.db.c_str());
  std::fflush(stdout);
  if (!options.url_file.empty()) {
    const std::string tmp = options.url_file + ".tmp";
    std::ofstream(tmp) << (*server)->url() << "\n";
    std::rename(tmp.c_str(), options.url_file.c_str());
  }
  signal(SIGPIPE, SIG_IGN);
  struct sigaction sa = {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  (*server)->Stop();
  return 0;
}

int Plot(const std::string& db, const std::string& run, const std::string& svg_path, bool log_x) {
  if (db.empty()) return Fail("plot reads the database: give --db FILE", 2);
  auto store = store::Store::Open(db, store::Store::Mode::kReadOnly);
  if (!store.ok()) return Fail(store.error().message, 2);
  auto r = (*store)->FindRun(run);
  if (!r.ok()) return Fail(r.error().message, 2);
  auto svg = FitnessSvg(**store, *r, log_x);
  if (!svg.ok()) return Fail(svg.error().message, 1);
  if (Status s = WriteFile(svg_path, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + *svg + "\n");
      !s.ok())
    return Fail(s.error().message, 2);
  return 0;
}

int Report(const ReportOptions& o) {
  if (o.db.empty()) return Fail("report reads the database: give --db FILE", 2);
  auto store = store::Store::Open(o.db, store::Store::Mode::kReadOnly);
  if (!store.ok()) return Fail(store.error().message, 2);
  auto run = (*store)->FindRun(o.run);
  if (!run.ok()) return Fail(run.error().message, 2);
  std::error_code ec;
  fs::create_directories(fs::path(o.out) / "assets", ec);
  if (ec) return Fail(o.out + ": cannot create the report folder: " + ec.message(), 2);

  // The run page's own parts, rendered for a folder: the same HTML the server shows.
  PageContext ctx;
  ctx.assets = viewer::AssetMode::kFolder;
  ctx.source = o.db;
  Response body = RunPage(**store, o.run, false, ctx, /*fragment=*/true);
  if (body.status != 200) return Fail("cannot render run " + o.run, 1);
  auto linear = FitnessSvg(**store, *run, false);
  auto logx = FitnessSvg(**store, *run, true);
  if (!linear.ok() || !logx.ok()) return Fail("cannot read the run's history", 1);
  if (Status s = WriteFile(o.out + "/fitness.svg", *linear + "\n"); !s.ok())
    return Fail(s.error().message, 1);
  if (Status s = WriteFile(o.out + "/fitness-logx.svg", *logx + "\n"); !s.ok())
    return Fail(s.error().message, 1);

  std::string replay_html;
  std::vector<std::string> scripts;
  auto best = (*store)->Best(run->id);
  if (best.ok() && best->has_value()) {
    const store::BestRecord& b = **best;
    if (Status s =
            WriteGenomeFile(o.out + "/best.genome", b.genome,
                            "run " + std::to_string(run->id) + " '" + run->name + "' generation " +
                                std::to_string(b.generation) + " index " + std::to_string(b.index));
        !s.ok())
      return Fail(s.error().message, 1);
    ReplayService replays(ReplayOptions(o.cache_dir, o.replay_wall_limit_seconds));
    auto files = SetupFilesFromStore(**store, run->setup_text);
    if (!files.ok()) return Fail("replay of the best individual: " + files.error().message, 1);
    // The setup and its files beside the genome: the report's replay command runs anywhere.
    auto setup = ParseSetupText(run->setup_text, "run " + std::to_string(run->id));
    if (!setup.ok()) return Fail(setup.error().message, 1);
    auto written = WriteSetupFilesInto(
        *setup, o.out,
        [&](const std::string& hash) -> Result<std::string> { return files->at(hash); });
    if (!written.ok()) return Fail(written.error().message, 1);
    if (Status s = WriteFile(o.out + "/setup.pbtxt", SetupToText(*setup)); !s.ok())
      return Fail(s.error().message, 1);
    auto path = replays.Make(
        {run->setup_text, run->setup_hash, b.genome, b.episode_seed, std::move(*files)});
    if (!path.ok()) return Fail("replay of the best individual: " + path.error().message, 1);
    const std::string json = ReadFile(*path);
    fs::copy_file(*path, o.out + "/best-replay.json", fs::copy_options::overwrite_existing, ec);
    // A script, not fetched JSON: browsers refuse fetch() from file:// pages.
    if (Status s = WriteFile(o.out + "/best-replay.js", "window.SIMLOID_REPLAY = " + json + ";\n");
        !s.ok())
      return Fail(s.error().message, 1);
    char fit[40];
    std::snprintf(fit, sizeof fit, "%.17g", b.fitness);
    replay_html =
        "<section class=\"card\"><h2>Best individual: generation " + std::to_string(b.generation) +
        ", #" + std::to_string(b.index) +
        "</h2><p>Stored fitness <span class=\"mono\" "
        "id=\"stored-fitness\">" +
        fit + "</span>, episode seed " + std::to_string(b.episode_seed) +
        ". Genome: <a href=\"best.genome\">best.genome</a> (replay it with <span class=\"mono\">"
        "evo-worker eval --setup setup.pbtxt --genome best.genome --episode-seed " +
        std::to_string(b.episode_seed) +
        "</span>), replay data: <a href=\"best-replay.json\">best-replay.json</a>.</p>"
        "<div id=\"replay-status\" class=\"status\">Loading the replay…</div><div id=\"replay\">"
        "</div></section><div id=\"replay-plots\"></div>";
    scripts = {"three.min.js", "OrbitControls.js", "plot.js", "best-replay.js", "replay.js"};
  } else {
    replay_html =
        "<section class=\"card\"><p class=\"dim\">No completed generation: no best individual to "
        "replay.</p></section>";
  }
  for (const std::string& name : viewer::AssetNames())
    if (Status s = WriteFile(o.out + "/assets/" + name, std::string(viewer::Asset(name))); !s.ok())
      return Fail(s.error().message, 1);
  for (const char* name : {"three.min.js", "OrbitControls.js"}) {
    auto text = viewer::ThreeJsFile(name);
    if (!text.ok()) return Fail(text.error().message, 1);
    if (Status s = WriteFile(o.out + "/assets/" + name, *text); !s.ok())
      return Fail(s.error().message, 1);
  }
  fs::rename(o.out + "/best-replay.js", o.out + "/assets/best-replay.js", ec);

  viewer::Page page;
  page.title = "Simloid Evo report: run " + std::to_string(run->id) + " " + run->name;
  page.crumbs_html = "report of run " + std::to_string(run->id) + " " + viewer::Escape(run->name) +
                     " from <span class=\"mono\">" + viewer::Escape(o.db) + "</span>";
  page.home_href = "index.html";
  // The live page's links point at the server; in a folder, the log-x plot is a file beside it.
  std::string parts = body.body;
  for (const char* link : {" href=\"/", " href=\"?"}) {
    for (size_t at = parts.find(link); at != std::string::npos; at = parts.find(link, at))
      parts.replace(at, 7, " data-server-href=\"");
  }
  page.body_html =
      "<h1>Run " + std::to_string(run->id) + " '" + viewer::Escape(run->name) + "'</h1>" + parts +
      "<section class=\"card\"><h2>Fitness, log-x</h2>" + *logx + "</section>" + replay_html +
      "<section class=\"card\"><h2>Setup</h2><pre id=\"setup\">" + viewer::Escape(run->setup_text) +
      "</pre></section><footer>Written by evo-ctl report; "
      "opens from disk, no server needed. Files: fitness.svg, fitness-logx.svg, best.genome, "
      "best-replay.json.</footer>";
  page.scripts = scripts;
  auto html = viewer::RenderPage(page, viewer::AssetMode::kFolder);
  if (!html.ok()) return Fail(html.error().message, 1);
  if (Status s = WriteFile(o.out + "/index.html", *html); !s.ok())
    return Fail(s.error().message, 1);
  std::printf("%s/index.html\n", o.out.c_str());
  return 0;
}

}  // namespace simloid::web
