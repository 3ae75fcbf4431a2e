#include "common/setup_cli.h"

#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "common/setup_loader.h"

namespace simloid {

void AddSetupOptions(CLI::App& command, SetupCli& cli, bool required) {
  auto* opt = command.add_option("--setup", cli.path, "setup file (protobuf text format)");
  if (required) opt->required();
  command
      .add_option("--set", cli.overrides, "override a setup field: field.path=value (repeatable)")
      ->take_all();
  command.add_flag("--dump-setup", cli.dump, "print the fully resolved setup and exit");
}

std::optional<Setup> LoadSetupForCommand(const SetupCli& cli, int& exit_code) {
  auto setup = LoadSetup({cli.path, cli.overrides});
  if (!setup) {
    std::fprintf(stderr, "error: %s\n", setup.error().message.c_str());
    exit_code = 2;
    return std::nullopt;
  }
  if (cli.dump) {
    std::cout << SetupToText(*setup);
    exit_code = 0;
    return std::nullopt;
  }
  exit_code = 0;
  return std::move(*setup);
}

}  // namespace simloid
