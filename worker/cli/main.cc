// evo-worker: headless ODE worker and the single-episode tools around it.
#include <cstdio>
#include <functional>

#include <CLI/CLI.hpp>

#include "simloid/build_info.h"
#include "worker/cli/command.h"

namespace simloid::cli {
std::vector<CommandAdder>& CommandRegistry() {
  static std::vector<CommandAdder> registry;
  return registry;
}
}  // namespace simloid::cli

int main(int argc, char** argv) {
  CLI::App app{"evo-worker: simulated Bioloid episodes, alone or pulled from an evo-master"};
  app.set_version_flag("--version", std::string("evo-worker ") + simloid::build::kBuildId);
  std::function<int()> action;
  for (auto& add : simloid::cli::CommandRegistry()) add(app, action);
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
