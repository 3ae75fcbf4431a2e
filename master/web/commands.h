#pragma once
// evo-ctl's viewer commands (serve, report, plot), here so evo_ctl_main.cc only declares them.
// Exit codes as every command: 0 ok, 1 failure, 2 bad input.
#include <string>

namespace simloid::web {

// Every evo-ctl command's error exit: "evo-ctl: MESSAGE" on stderr, then `code`.
int Fail(const std::string& message, int code = 1);

struct ServeOptions {
  std::string db;
  std::string http = "127.0.0.1:8080";
  std::string url_file;   // written once listening (tests, scripts)
  std::string cache_dir;  // replay cache; default DefaultReplayCacheDir()
  double replay_wall_limit_seconds = 120;
};
// Serves until SIGINT/SIGTERM.
int Serve(const ServeOptions& options);

struct ReportOptions {
  std::string db, run, out;
  std::string cache_dir;
  double replay_wall_limit_seconds = 300;
};
// DIR/index.html with SVG plots and the best individual's replay, opening from file://.
int Report(const ReportOptions& options);

int Plot(const std::string& db, const std::string& run, const std::string& svg_path, bool log_x);

}  // namespace simloid::web
