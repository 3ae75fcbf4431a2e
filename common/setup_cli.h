#pragma once
// The --setup FILE / --set k=v / --dump-setup trio that every command taking a setup shares.
#include <optional>
#include <string>
#include <vector>

#include "proto/setup.pb.h"

// Declared, not included: CLI11 costs every file that includes it about 10 s of compiling, and
// the command files that take a setup only need the struct below.
namespace CLI {
class App;
}

namespace simloid {

struct SetupCli {
  std::string path;
  std::vector<std::string> overrides;
  bool dump = false;
};

void AddSetupOptions(CLI::App& command, SetupCli& cli, bool required = true);

// Loads the setup. On an error prints it to stderr and sets exit_code = 2; with --dump-setup
// prints the resolved setup and sets exit_code = 0. Returns a setup only when the command
// should go on.
std::optional<Setup> LoadSetupForCommand(const SetupCli& cli, int& exit_code);

}  // namespace simloid
