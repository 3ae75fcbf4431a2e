// evo-worker robustness: one genome in N randomized worlds that evolution never meets (issue 7).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>

#include "common/json_io.h"
#include "common/seeds.h"
#include "common/setup_cli.h"
#include "common/setup_loader.h"
#include "simloid/build_info.h"
#include "worker/cli/commands.h"
#include "worker/cli/replay_output.h"
#include "worker/controllers/controller_registry.h"
#include "worker/episode/episode.h"
#include "worker/episode/replay.h"
#include "worker/gait/gait_json.h"

namespace simloid::cli {
namespace {

// Linear interpolation between order statistics, as AggregateFitness's QUANTILE.
double Quantile(const std::vector<double>& sorted, double q) {
  Evaluation e;
  e.set_aggregate(Evaluation::QUANTILE);
  e.set_quantile(q);
  return AggregateFitness(e, sorted);
}

}  // namespace

int RunRobustness(const RobustnessOptions& o) {
  int code = 0;
  auto setup = LoadSetupForCommand(o.setup, code);
  if (!setup) return code;
  if (o.trials == 0) {
    std::fprintf(stderr, "error: --trials: expected at least 1, got 0\n");
    return 2;
  }
  if (!o.suite_path.empty()) {
    // A suite is a setup file whose randomization section replaces the setup's; it is read
    // like one, so its errors name file:line.
    auto suite = LoadSetup({o.suite_path, {}});
    if (!suite) {
      std::fprintf(stderr, "error: %s\n", suite.error().message.c_str());
      return 2;
    }
    *setup->mutable_randomization() = suite->randomization();
  }
  auto genome = ReadGenomeForSetup(*setup, o.genome_path);
  if (!genome) {
    std::fprintf(stderr, "error: %s\n", genome.error().message.c_str());
    return 2;
  }
  // One chosen trial's replay for the viewers (`evo-worker view`, the web pages); opened before
  // the trials so a bad path or index costs no simulation.
  std::ofstream replay_out;
  ReplayRecorder replay;
  if (!o.replay_path.empty()) {
    if (o.replay_trial >= o.trials) {
      std::fprintf(stderr,
                   "error: --replay-trial: expected a trial index below --trials (%u), got %u\n",
                   o.trials, o.replay_trial);
      return 2;
    }
    if (!OpenReplayOutput(*setup, o.replay_path, replay_out)) return 2;
  }
  std::vector<double> fitness;
  std::vector<std::string> reasons;  // per trial, "" = no abort
  std::vector<gait::GaitFigures> gaits;
  std::map<std::string, int> aborts;
  int clean = 0;
  double wall = 0;
  for (uint32_t i = 0; i < o.trials; ++i) {
    // A seed purpose of its own: these worlds never occur in a run of this setup.
    const uint64_t seed = DeriveSeed(setup->seed(), 0, i, kSeedPurposeRobustness);
    EpisodeOptions options;
    const bool record = !o.replay_path.empty() && i == o.replay_trial;
    if (record) options.replay = &replay;
    auto r = RunEpisode(*setup, *genome, seed, options);
    if (!r) {
      std::fprintf(stderr, "error: %s\n", r.error().message.c_str());
      return 2;
    }
    if (record) {
      replay.Write(replay_out, *setup, seed, *r);
      replay_out.close();
      if (!replay_out) {
        std::fprintf(stderr, "error: %s: cannot write the replay\n", o.replay_path.c_str());
        return 1;
      }
    }
    fitness.push_back(r->fitness);
    reasons.push_back(r->aborted ? r->abort_reason : "");
    gaits.push_back(r->gait);
    wall += r->wall_seconds;
    if (r->aborted) {
      ++aborts[r->abort_reason];
    } else {
      ++clean;
    }
  }
  std::vector<double> sorted = fitness;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (double f : fitness) sum += f;
  const double mean = sum / static_cast<double>(fitness.size());
  const double no_abort = static_cast<double>(clean) / static_cast<double>(fitness.size());
  if (o.json) {
    Json v = Json::object();
    v["trials"] = static_cast<uint64_t>(o.trials);
    v["mean"] = mean;
    v["min"] = sorted.front();
    v["max"] = sorted.back();
    v["q10"] = Quantile(sorted, 0.1);
    v["q50"] = Quantile(sorted, 0.5);
    v["q90"] = Quantile(sorted, 0.9);
    v["no_abort_fraction"] = no_abort;
    Json by_reason = Json::object();
    for (const auto& [reason, n] : aborts) by_reason[reason] = n;
    v["aborts"] = by_reason;
    Json all = Json::array();
    for (double f : fitness) all.push_back(f);
    v["fitness"] = all;
    Json why = Json::array();
    for (const auto& reason : reasons) why.push_back(reason);
    v["abort_reasons"] = why;
    // Per trial, and each figure's median over the trials (docs/gait-figures.md).
    Json gait = Json::array();
    for (const auto& g : gaits) gait.push_back(gait::GaitFiguresJson(g));
    v["gait"] = gait;
    v["gait_median"] = gait::GaitFiguresJson(gait::MedianGaitFigures(gaits));
    v["setup"] = setup->name();
    v["suite"] = o.suite_path;
    v["wall_seconds"] = wall;
    v["build_id"] = build::kBuildId;
    std::cout << DumpJson(v) << "\n";
  } else {
    std::printf("setup          %s\n", setup->name().c_str());
    std::printf("trials         %u\n", o.trials);
    std::printf("fitness        mean %.4f  min %.4f  q10 %.4f  q50 %.4f  q90 %.4f  max %.4f\n",
                mean, sorted.front(), Quantile(sorted, 0.1), Quantile(sorted, 0.5),
                Quantile(sorted, 0.9), sorted.back());
    std::printf("without abort  %.0f %%\n", 100 * no_abort);
    const gait::GaitFigures m = gait::MedianGaitFigures(gaits);
    std::printf(
        "gait median    touchdowns L %d R %d  clearance L %.1f R %.1f mm  alternation "
        "%.2f  slip L %.0f R %.0f %%\n",
        m.left.touchdowns, m.right.touchdowns, 1e3 * m.left.median_clearance_m,
        1e3 * m.right.median_clearance_m, m.alternation, 100 * m.left.slip, 100 * m.right.slip);
    for (const auto& [reason, n] : aborts)
      std::printf("aborted        %d x %s\n", n, reason.c_str());
    std::printf("build          %s\n", build::kBuildId);
  }
  return 0;
}

}  // namespace simloid::cli
