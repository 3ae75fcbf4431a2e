#pragma once
// evo-worker is one binary with subcommands (robot, eval, bench, genome, controller,
// export-keyframes, robustness, serve, view, ax12-bus) and a worker mode (--master). Each command
// lives in its own file as an options struct and a Run function; main.cc declares every command's
// options to CLI11. That split is for the build: CLI11 (Debian's 2.1, header only) costs each
// file that includes it about 10 s of compiler time, so one file of evo-worker includes it
// instead of twelve. A new command adds its struct and Run here, its file, and its options in
// main.cc.
//
// A Run function returns the exit code: 0 ok, 1 failure, 2 bad input.
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "common/setup_cli.h"
#include "worker/remote/tcp_server.h"

namespace simloid::cli {

// A Run function's bad-input exit: "error: MESSAGE" on stderr, then 2.
inline int Fail(const std::string& message) {
  std::fprintf(stderr, "error: %s\n", message.c_str());
  return 2;
}

struct BenchOptions {
  SetupCli setup;
  int rounds = 5;
  int steps = 2000;
  bool json = false;
};
int RunBench(const BenchOptions& o);

struct ControllerOptions {
  SetupCli setup;
  std::string genome_path;
  double seconds = 0;
  bool csv = false;
};
int RunController(const ControllerOptions& o);

struct EvalOptions {
  SetupCli setup;
  std::string genome_path;
  std::string trace_path;
  std::string replay_path;
  std::optional<uint64_t> episode_seed;
  bool json = false;
};
int RunEval(const EvalOptions& o);

struct ExportOptions {
  SetupCli setup;
  std::string genome_path;
  double hz = 10;
  bool period = false;
  double seconds = 0;  // 0 = task.episode_seconds
  std::string out_path;
  std::string format = "keyframes";
  std::vector<std::string> invert;
};
int RunExport(const ExportOptions& o);

struct GenomeOptions {
  SetupCli setup;
  bool json = false;
};
int RunGenome(const GenomeOptions& o);

struct RobotOptions {
  std::string model;
  bool json = false;
};
int RunRobot(const RobotOptions& o);

struct RobustnessOptions {
  SetupCli setup;
  std::string genome_path;
  std::string suite_path;
  uint32_t trials = 20;
  std::string replay_path;
  uint32_t replay_trial = 0;
  bool json = false;
};
int RunRobustness(const RobustnessOptions& o);

// AX-12 ids 1..servos, emulated (worker/dynamixel/emulator.h) until SIGINT or SIGTERM.
struct Ax12BusOptions {
  bool pty = false;
  int servos = 19;
};
int RunAx12Bus(const Ax12BusOptions& o);

struct ServeOptions {
  SetupCli setup;
  remote::ServerOptions server;
  double idle_timeout_seconds = 120;
};
int RunServe(ServeOptions& o);

struct ViewOptions {
  SetupCli setup;
  std::string genome_path, out_path;
  std::optional<uint64_t> episode_seed;
};
int RunView(const ViewOptions& o);

// Worker mode (no subcommand): --master ENDPOINT and the options beside it.
struct WorkerFlags {
  std::string endpoint;
  uint32_t jobs = 0;
  std::string name;
  uint32_t prefetch = 0;
  uint32_t test_delay_ms = 0;
  std::string keys_dir, server_key, key;
};
int RunWorkerFlags(const WorkerFlags& flags);

}  // namespace simloid::cli
