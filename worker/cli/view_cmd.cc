// evo-worker view: one episode here, written as a self-contained HTML replay page (three.js,
// the player and the plots inside the one file, no server needed).
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

#include "common/seeds.h"
#include "common/setup_cli.h"
#include "viewer/viewer.h"
#include "worker/cli/commands.h"
#include "worker/controllers/controller_registry.h"
#include "worker/episode/episode.h"
#include "worker/episode/replay.h"
#include "worker/tasks/task_registry.h"

namespace simloid::cli {

int RunView(const ViewOptions& o) {
  int code = 0;
  auto setup = LoadSetupForCommand(o.setup, code);
  if (!setup) return code;
  if (IsAnalyticTask(setup->task().type())) {
    std::fprintf(stderr, "error: task.type %s has no physics to view\n",
                 setup->task().type().c_str());
    return 2;
  }
  auto genome = ReadGenomeForSetup(*setup, o.genome_path);
  if (!genome) {
    std::fprintf(stderr, "error: %s\n", genome.error().message.c_str());
    return 2;
  }
  std::ofstream out(o.out_path, std::ios::trunc);
  if (!out) {
    std::fprintf(stderr, "error: %s: cannot open for writing\n", o.out_path.c_str());
    return 2;
  }
  const uint64_t seed = o.episode_seed.value_or(
      EpisodeSeed(setup->seed(), setup->evolution().randomize_episodes(), 0));
  ReplayRecorder replay;
  EpisodeOptions options;
  options.replay = &replay;
  auto result = RunEpisode(*setup, *genome, seed, options);
  if (!result) {
    std::fprintf(stderr, "error: %s\n", result.error().message.c_str());
    return 2;
  }
  std::ostringstream json;
  replay.Write(json, *setup, seed, *result);
  const std::string title = setup->name() + (o.genome_path.empty() ? "" : ": " + o.genome_path);
  char fit[40];
  std::snprintf(fit, sizeof fit, "%.17g", result->fitness);
  auto page = viewer::ReplayPage(
      json.str(), title,
      "<p class=\"dim\">Written by <span class=\"mono\">evo-worker view</span>: fitness " +
          std::string(fit) + ", episode seed " + std::to_string(seed) + ".</p>",
      viewer::AssetMode::kInline);
  if (!page) {
    std::fprintf(stderr, "error: %s\n", page.error().message.c_str());
    return 1;
  }
  out << *page;
  out.close();
  if (!out) {
    std::fprintf(stderr, "error: %s: cannot write\n", o.out_path.c_str());
    return 1;
  }
  std::printf("%s (fitness %s)\n", o.out_path.c_str(), fit);
  return 0;
}

}  // namespace simloid::cli
