#pragma once
// evo-worker is one binary with subcommands (robot, eval, bench, genome, controller,
// export-keyframes) and a worker mode (--master). Each lives in its own file and registers
// itself here, so adding a command touches no shared code.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace simloid::cli {

// Adds a subcommand or top-level options to `app`. When the user selects it, the callback it
// installs on its subcommand sets `action`, which main runs after parsing; its return value is
// the exit code (0 ok, 1 failure, 2 bad input).
using CommandAdder = std::function<void(CLI::App& app, std::function<int()>& action)>;

std::vector<CommandAdder>& CommandRegistry();

// --genome FILE, the same option for every command that plays a genome.
inline CLI::Option* AddGenomeOption(CLI::App& cmd, std::string& path) {
  return cmd.add_option("--genome", path,
                        "genome file (default: the controller's initial values)");
}

struct CommandRegistrar {
  explicit CommandRegistrar(CommandAdder adder) { CommandRegistry().push_back(std::move(adder)); }
};

}  // namespace simloid::cli
