#pragma once
// The --setup FILE / --set k=v / --dump-setup trio that every command taking a setup shares.
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "proto/setup.pb.h"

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
