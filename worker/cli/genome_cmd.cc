// evo-worker genome: the genome layout of a setup's controller (size, and per gene its name,
// range and initial value), so people and scripts can read and write genome files by name.
#include <cstdio>
#include <iostream>

#include "common/json_io.h"
#include "common/setup_cli.h"
#include "worker/cli/commands.h"
#include "worker/controllers/controller_registry.h"

namespace simloid::cli {

int RunGenome(const GenomeOptions& o) {
  int code = 0;
  auto setup = LoadSetupForCommand(o.setup, code);
  if (!setup) return code;
  auto layout = GenomeLayoutForSetup(*setup);
  if (!layout) {
    std::fprintf(stderr, "error: %s\n", layout.error().message.c_str());
    return 2;
  }
  if (o.json) {
    Json genes = Json::array();
    for (const Gene& g : *layout) {
      Json gene = Json::object();
      gene["name"] = g.name;
      gene["min"] = g.min;
      gene["max"] = g.max;
      gene["init"] = g.init;
      genes.push_back(std::move(gene));
    }
    Json v = Json::object();
    v["size"] = static_cast<uint64_t>(layout->size());
    v["genes"] = std::move(genes);
    std::cout << DumpJson(v) << "\n";
    return 0;
  }
  std::printf("controller %s: %zu genes\n", setup->controller().type().c_str(), layout->size());
  if (layout->empty()) return 0;
  std::printf("%5s  %-24s %10s %10s %10s\n", "index", "name", "min", "max", "init");
  for (size_t i = 0; i < layout->size(); ++i) {
    const Gene& g = (*layout)[i];
    std::printf("%5zu  %-24s %10.6f %10.6f %10.6f\n", i, g.name.c_str(), g.min, g.max, g.init);
  }
  return 0;
}

}  // namespace simloid::cli
