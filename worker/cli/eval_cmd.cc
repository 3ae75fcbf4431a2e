// evo-worker eval: one episode here, no master needed.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "common/json_io.h"
#include "common/seeds.h"
#include "common/setup_cli.h"
#include "simloid/build_info.h"
#include "worker/cli/commands.h"
#include "worker/cli/replay_output.h"
#include "worker/controllers/controller_registry.h"
#include "worker/episode/episode.h"
#include "worker/episode/replay.h"
#include "worker/gait/gait_json.h"
#include "worker/tasks/step_rule.h"

namespace simloid::cli {
namespace {

// Without --genome the controller's own initial values are played (all zeros for most).

// The gait figures in four lines (docs/gait-figures.md); lengths in mm, angles in degrees.
void PrintGait(const gait::GaitFigures& g) {
  const gait::FootFigures &l = g.left, &r = g.right;
  std::printf(
      "touchdowns     L %d  R %d  (%.2f, %.2f steps/s)  scuffs L %d  R %d  alternation %.2f  "
      "double support %.0f %%\n",
      l.touchdowns, r.touchdowns, l.steps_per_second, r.steps_per_second, l.scuffs, r.scuffs,
      g.alternation, 100 * g.double_support);
  std::printf(
      "clearance      L %.1f mm (max %.1f, lift %.1f)  R %.1f mm (max %.1f, lift %.1f)  above "
      "stance at %.1f, %.1f mm\n",
      1e3 * l.median_clearance_m, 1e3 * l.max_clearance_m, 1e3 * l.max_lift_m,
      1e3 * r.median_clearance_m, 1e3 * r.max_clearance_m, 1e3 * r.max_lift_m,
      1e3 * l.stance_height_m, 1e3 * r.stance_height_m);
  std::printf("slip           L %.0f %%  R %.0f %%  stance yaw L %.0f deg  R %.0f deg\n",
              100 * l.slip, 100 * r.slip, l.stance_yaw_deg, r.stance_yaw_deg);
  std::printf("body           hip drop %.1f mm  tilt %.1f deg  init phase %.1f mm, %.1f deg\n",
              1e3 * g.max_hip_drop_m, g.max_tilt_deg, 1e3 * g.init_displacement_m, g.init_yaw_deg);
}

}  // namespace

int RunEval(const EvalOptions& o) {
  int code = 0;
  auto setup = LoadSetupForCommand(o.setup, code);
  if (!setup) return code;
  auto genome = ReadGenomeForSetup(*setup, o.genome_path);
  if (!genome) {
    std::fprintf(stderr, "error: %s\n", genome.error().message.c_str());
    return 2;
  }
  std::ofstream trace;
  EpisodeOptions options;
  if (!o.trace_path.empty()) {
    trace.open(o.trace_path, std::ios::trunc);
    if (!trace) {
      std::fprintf(stderr, "error: %s: cannot open trace file for writing\n", o.trace_path.c_str());
      return 2;
    }
    options.trace = &trace;
  }
  // Opened before the episode so a bad path costs no simulation.
  std::ofstream replay_out;
  ReplayRecorder replay;
  if (!o.replay_path.empty()) {
    if (!OpenReplayOutput(*setup, o.replay_path, replay_out)) return 2;
    options.replay = &replay;
  }
  // By default the episode every generation of a run without randomized episodes meets, so the
  // fitness `evo-ctl best` reports is replayed bit for bit.
  const uint64_t episode_seed = o.episode_seed.value_or(
      EpisodeSeed(setup->seed(), setup->evolution().randomize_episodes(), 0));
  // setup.evaluation.episodes > 1: the genome's fitness is the aggregate over K worlds, as a
  // run stores it; a trace then shows episode 0.
  std::vector<double> episode_fitness;
  Result<EpisodeResult> result = MakeError("");
  if (setup->evaluation().episodes() > 1) {
    auto all = EvaluateGenome(*setup, *genome, episode_seed);
    if (!all) {
      std::fprintf(stderr, "error: %s\n", all.error().message.c_str());
      return 2;
    }
    if (options.trace != nullptr) (void)RunEpisode(*setup, *genome, episode_seed, options);
    for (const auto& e : all->episodes) episode_fitness.push_back(e.fitness);
    result = all->aggregate;
  } else {
    result = RunEpisode(*setup, *genome, episode_seed, options);
  }
  if (!result) {
    std::fprintf(stderr, "error: %s\n", result.error().message.c_str());
    return 2;
  }
  if (options.replay != nullptr) {
    replay.Write(replay_out, *setup, episode_seed, *result);
    replay_out.close();
    if (!replay_out) {
      std::fprintf(stderr, "error: %s: cannot write the replay\n", o.replay_path.c_str());
      return 1;
    }
  }
  double steps_per_second = result->wall_seconds > 0 ? result->steps / result->wall_seconds : 0;
  double real_time_factor =
      result->wall_seconds > 0 ? result->sim_seconds / result->wall_seconds : 0;
  if (o.json) {
    Json v = Json::object();
    v["fitness"] = result->fitness;
    v["sim_seconds"] = result->sim_seconds;
    v["steps"] = result->steps;
    v["aborted"] = result->aborted;
    v["abort_reason"] = result->abort_reason;
    v["wall_seconds"] = result->wall_seconds;
    v["steps_per_second"] = steps_per_second;
    v["real_time_factor"] = real_time_factor;
    v["peak_power_w"] = result->peak_power_w;
    v["energy_j"] = result->energy_j;
    v["cost_of_transport"] = result->cost_of_transport;  // null when it did not move
    v["torque_saturation"] = result->torque_saturation;
    v["task_fitness"] = result->task_fitness;
    v["step_factor"] = result->step_factor;
    // With episodes K > 1: each figure's mean over the K episodes.
    v["gait"] = gait::GaitFiguresJson(result->gait);
    if (!episode_fitness.empty()) {
      Json all = Json::array();
      for (double f : episode_fitness) all.push_back(f);
      v["episode_fitness"] = all;
    }
    v["setup"] = setup->name();
    // A decimal string, as in `evo-ctl best --json` and replay files: seeds use all 64 bits,
    // and JavaScript (the viewer reads replay headers) rounds numbers above 2^53.
    v["episode_seed"] = std::to_string(episode_seed);
    v["build_id"] = build::kBuildId;
    std::cout << DumpJson(v) << "\n";
  } else {
    std::printf("setup          %s\n", setup->name().c_str());
    std::printf("episode seed   %llu\n", static_cast<unsigned long long>(episode_seed));
    std::printf("fitness        %.17g\n", result->fitness);
    std::printf("sim seconds    %.3f\n", result->sim_seconds);
    std::printf("steps          %llu\n", static_cast<unsigned long long>(result->steps));
    std::printf("aborted        %s%s%s\n", result->aborted ? "yes (" : "no",
                result->abort_reason.c_str(), result->aborted ? ")" : "");
    std::printf("peak power     %.3f W\n", result->peak_power_w);
    std::printf("energy         %.3f J (cost of transport %.3f)\n", result->energy_j,
                result->cost_of_transport);
    std::printf("at torque cap  %.1f %% of servo-steps\n", 100 * result->torque_saturation);
    PrintGait(result->gait);
    if (StepRuleActive(setup->task().step_rule()))
      std::printf("step rule      kept %.3f of the task's score %.6g\n", result->step_factor,
                  result->task_fitness);
    for (size_t k = 0; k < episode_fitness.size(); ++k)
      std::printf("episode %-6zu %.17g\n", k, episode_fitness[k]);
    std::printf("wall seconds   %.3f\n", result->wall_seconds);
    std::printf("steps/second   %.0f (real-time factor %.1f)\n", steps_per_second,
                real_time_factor);
    std::printf("build          %s\n", build::kBuildId);
  }
  return 0;
}

}  // namespace simloid::cli
