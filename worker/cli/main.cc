// evo-worker: headless ODE worker and the single-episode tools around it. The one file of
// evo-worker that includes CLI11 (worker/cli/commands.h says why): every command's options are
// declared here, in the order `evo-worker --help` lists them.
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "simloid/build_info.h"
#include "worker/cli/commands.h"

namespace simloid::cli {
namespace {

// --genome FILE, the same option for every command that plays a genome.
CLI::Option* AddGenomeOption(CLI::App& cmd, std::string& path) {
  return cmd.add_option("--genome", path, "genome file (default: the controller's initial values)");
}

// Each adds a subcommand (or top-level options) to `app`. When the user selects it, the
// callback it installs sets `action`, which main runs after parsing.
void AddBenchCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "steps per second of the episode loop vs bare ODE");
  AddSetupOptions(*cmd, opts->setup, /*required=*/false);
  cmd->add_option("--rounds", opts->rounds, "alternating measurement rounds")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--steps", opts->steps, "physics steps per round")
      ->check(CLI::Range(10, 10000000));
  cmd->add_flag("--json", opts->json, "print the result as JSON");
  cmd->callback([opts, &action] { action = [opts] { return RunBench(*opts); }; });
}

void AddControllerCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<ControllerOptions>();
  CLI::App* cmd = app.add_subcommand(
      "controller", "print the controller's target angles (radians) over time, without physics");
  AddSetupOptions(*cmd, opts->setup);
  AddGenomeOption(*cmd, opts->genome_path);
  cmd->add_option("--seconds", opts->seconds, "simulated seconds to print")->required();
  cmd->add_flag("--csv", opts->csv, "comma-separated, full precision");
  cmd->callback([opts, &action] { action = [opts] { return RunController(*opts); }; });
}

void AddEvalCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand("eval", "run one episode here and print its result");
  AddSetupOptions(*cmd, opts->setup);
  AddGenomeOption(*cmd, opts->genome_path);
  cmd->add_option("--episode-seed", opts->episode_seed,
                  "episode seed (default: generation 0's, as evo-ctl best reports it)");
  cmd->add_option("--trace", opts->trace_path, "write one CSV row per physics step to this file");
  cmd->add_option(
      "--replay", opts->replay_path,
      "write the episode for the viewers (link poses, contacts, servos at 50 fps) as JSON");
  cmd->add_flag("--json", opts->json, "print the result as JSON");
  cmd->callback([opts, &action] { action = [opts] { return RunEval(*opts); }; });
}

void AddExportKeyframesCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export-keyframes", "record the controller's targets as keyframes (or a RoboPlus .mtn file)");
  AddSetupOptions(*cmd, opts->setup);
  AddGenomeOption(*cmd, opts->genome_path);
  cmd->add_option("--hz", opts->hz, "keyframes per second (default 10, §5.2)");
  cmd->add_flag("--period", opts->period, "export one full-step period as a loop");
  cmd->add_option("--seconds", opts->seconds,
                  "seconds to record (default task.episode_seconds; with --period: to search)");
  cmd->add_option("--out", opts->out_path, "output file")->required();
  cmd->add_option("--format", opts->format, "keyframes (default) or mtn");
  cmd->add_option("--invert", opts->invert,
                  "mtn only: flip this servo's unit direction (repeatable; see docs/keyframes.md)");
  cmd->callback([opts, &action] { action = [opts] { return RunExport(*opts); }; });
}

void AddGenomeCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<GenomeOptions>();
  CLI::App* cmd = app.add_subcommand("genome", "print the genome layout of the setup's controller");
  AddSetupOptions(*cmd, opts->setup);
  cmd->add_flag("--json", opts->json, "print {size, genes: [{name, min, max, init}]} as JSON");
  cmd->callback([opts, &action] { action = [opts] { return RunGenome(*opts); }; });
}

void AddRobotCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<RobotOptions>();
  CLI::App* cmd = app.add_subcommand("robot", "describe a robot model (URDF) as it is simulated");
  cmd->add_option("--model", opts->model,
                  "URDF file (default: the default setup's robot.model, bioloid.urdf)");
  cmd->add_flag("--json", opts->json, "print the description as JSON");
  cmd->callback([opts, &action] { action = [opts] { return RunRobot(*opts); }; });
}

void AddRobustnessCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<RobustnessOptions>();
  CLI::App* cmd = app.add_subcommand(
      "robustness", "play a genome in N randomized worlds that evolution never meets");
  AddSetupOptions(*cmd, opts->setup);
  AddGenomeOption(*cmd, opts->genome_path);
  cmd->add_option("--trials", opts->trials, "number of worlds (default 20)");
  cmd->add_option("--suite", opts->suite_path,
                  "setup file whose randomization section replaces the setup's "
                  "(e.g. deploy/suites/standard.pbtxt)");
  cmd->add_option("--replay", opts->replay_path,
                  "write one trial for the viewers (as eval --replay) to this JSON file");
  cmd->add_option("--replay-trial", opts->replay_trial,
                  "which trial --replay records: its index in the JSON fitness list (default 0)");
  cmd->add_flag("--json", opts->json, "print the result as JSON");
  cmd->callback([opts, &action] { action = [opts] { return RunRobustness(*opts); }; });
}

void AddServeCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<ServeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "serve", "let external controllers drive the robot over TCP, one episode per connection");
  AddSetupOptions(*cmd, opts->setup);
  cmd->add_option("--listen", opts->server.listen, "host:port to listen on (port 0: any free one)")
      ->capture_default_str();
  cmd->add_option("--max-sessions", opts->server.max_sessions,
                  "connections served at once; more are refused with an error line")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--idle-timeout", opts->idle_timeout_seconds,
                  "seconds a client may stay silent before it is disconnected")
      ->capture_default_str();
  cmd->add_option("--max-line", opts->server.max_line_bytes, "longest command line in bytes")
      ->capture_default_str()
      ->check(CLI::Range(256, 1 << 20));
  cmd->callback([opts, &action] { action = [opts] { return RunServe(*opts); }; });
}

void AddAx12BusCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<Ax12BusOptions>();
  CLI::App* cmd = app.add_subcommand(
      "ax12-bus", "emulate a chain of AX-12 servos on a pseudo-terminal; prints its path");
  cmd->add_flag("--pty", opts->pty, "serve on a new pseudo-terminal (the only front there is)");
  cmd->add_option("--servos", opts->servos, "servos with ids 1..N")
      ->capture_default_str()
      ->check(CLI::Range(1, 253));
  cmd->callback([opts, &action] { action = [opts] { return RunAx12Bus(*opts); }; });
}

void AddViewCommand(CLI::App& app, std::function<int()>& action) {
  auto opts = std::make_shared<ViewOptions>();
  CLI::App* cmd = app.add_subcommand("view", "run one episode and write it as an HTML replay page");
  AddSetupOptions(*cmd, opts->setup);
  AddGenomeOption(*cmd, opts->genome_path);
  cmd->add_option("--episode-seed", opts->episode_seed,
                  "episode seed (default: generation 0's, as evo-ctl best reports it)");
  cmd->add_option("--out", opts->out_path, "HTML file to write (self-contained)")->required();
  cmd->callback([opts, &action] { action = [opts] { return RunView(*opts); }; });
}

void AddWorkerModeOptions(CLI::App& app, std::function<int()>& action) {
  static WorkerFlags flags;
  app.add_option_function<std::string>(
         "--master",
         [&action](const std::string& endpoint) {
           flags.endpoint = endpoint;
           action = [] { return RunWorkerFlags(flags); };
         },
         "Worker mode: pull episodes from the evo-master at tcp://HOST:PORT until "
         "SIGINT/SIGTERM")
      ->type_name("ENDPOINT");
  app.add_option("--jobs", flags.jobs,
                 "Worker mode: episodes in parallel, one process each (default: cores)")
      ->check(CLI::Range(1u, 4096u));
  app.add_option("--name", flags.name,
                 "Worker mode: name shown by evo-ctl (default host:pid; processes NAME/1..N)");
  app.add_option("--prefetch", flags.prefetch,
                 "Worker mode: items queued per process beyond the running one (default 0)")
      ->check(CLI::Range(0u, 64u));
  app.add_option("--keys", flags.keys_dir,
                 "Worker mode: CURVE keys: DIR/server.key and DIR/worker.key_secret "
                 "(evo-ctl keygen)");
  app.add_option("--server-key", flags.server_key,
                 "Worker mode: the master's public key file (instead of DIR/server.key)");
  app.add_option("--key", flags.key,
                 "Worker mode: this worker's key pair file (instead of DIR/worker.key_secret)");
  // Testing only (hidden): gives the fault-injection tests episodes to interrupt.
  app.add_option("--test-episode-delay-ms", flags.test_delay_ms)->group("");
}

}  // namespace

void AddCommands(CLI::App& app, std::function<int()>& action) {
  AddAx12BusCommand(app, action);
  AddBenchCommand(app, action);
  AddControllerCommand(app, action);
  AddEvalCommand(app, action);
  AddExportKeyframesCommand(app, action);
  AddGenomeCommand(app, action);
  AddRobotCommand(app, action);
  AddRobustnessCommand(app, action);
  AddServeCommand(app, action);
  AddViewCommand(app, action);
  AddWorkerModeOptions(app, action);
}

}  // namespace simloid::cli

int main(int argc, char** argv) {
  CLI::App app{"evo-worker: simulated Bioloid episodes, alone or pulled from an evo-master"};
  app.set_version_flag("--version", std::string("evo-worker ") + simloid::build::kBuildId);
  std::function<int()> action;
  simloid::cli::AddCommands(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    // CLI11 uses 0 for --help/--version and 105/106... for bad usage; our contract is 2.
    return code == 0 ? 0 : 2;
  }
  if (!action) {
    std::fputs(app.help().c_str(), stderr);
    return 2;
  }
  return action();
}
