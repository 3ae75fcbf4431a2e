#pragma once
// One episode: build the world from the setup, blend from the zero pose to the controller's
// start pose (init phase), run controller + servos + physics with the task's abort checks every
// step. A pure function of (setup, genome, episode seed) on one build: tests compare bits.
#include <cstdint>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/gait/gait_tracker.h"

namespace simloid {

struct EpisodeResult {
  double fitness = 0;
  double sim_seconds = 0;  // simulated time including the init phase
  uint64_t steps = 0;      // physics steps including the init phase
  bool aborted = false;
  std::string abort_reason;  // "", "fell", "off_line", "left_circle", "unstable", "wall_limit"
  double wall_seconds = 0;
  // What the episode cost (issue 7), over all servos and physics steps, init phase included:
  // the highest mechanical power one servo gave (tau * omega, W), the mechanical work of all
  // servos (sum of |tau * omega| * step, J), that work over weight times the horizontal
  // distance the feet midpoint covered (NaN under 1 mm), and the share of servo-steps at the
  // motor's torque bound.
  double peak_power_w = 0;
  double energy_j = 0;
  double cost_of_transport = 0;
  double torque_saturation = 0;
  // The share of a positive score kept by the stepping rule (task.step_rule; 1 when it is off,
  // for stand and for scores <= 0), and the task's score before that rule and before
  // task.energy_penalty_per_j.
  double step_factor = 1;
  double task_fitness = 0;
  // Whether the motion was walking (docs/gait-figures.md): touchdowns, clearance,
  // slip, alternation, from every physics step. Reading them changes no fitness bit.
  gait::GaitFigures gait;
};

class ReplayRecorder;

struct EpisodeOptions {
  // One CSV row per physics step: time, target and actual angle of every servo, hip position,
  // sensor values. nullptr = no trace.
  std::ostream* trace = nullptr;
  // Frames for the viewers (replay.h); recording never changes the result. nullptr = none.
  ReplayRecorder* replay = nullptr;
};

Result<EpisodeResult> RunEpisode(const Setup& setup, std::span<const double> genome,
                                 uint64_t episode_seed, const EpisodeOptions& options = {});

// Robust fitness (setup.evaluation, issue 7): a genome's K episodes and their aggregate.
struct GenomeEvaluation {
  // fitness: the aggregate; steps, sim and wall seconds: summed; aborted: any episode; the
  // abort reason and costs: the first aborted episode's reason, the episodes' mean cost; gait:
  // each figure's mean over the episodes (gait::MeanGaitFigures, counts rounded).
  EpisodeResult aggregate;
  std::vector<EpisodeResult> episodes;  // in k order
};

// Episode k's seed: k = 0 plays the work item's seed itself (so K = 1 is the single episode of
// before), k >= 1 derive from it (kSeedPurposeEvaluation). Every individual of a generation
// gets the same item seed, hence the same K worlds: common random numbers.
uint64_t EvaluationEpisodeSeed(uint64_t episode_seed, uint32_t k);

// MEAN, MIN or the QUANTILE q (linear between order statistics) of `fitness`.
double AggregateFitness(const Evaluation& evaluation, std::vector<double> fitness);

Result<GenomeEvaluation> EvaluateGenome(const Setup& setup, std::span<const double> genome,
                                        uint64_t episode_seed);

}  // namespace simloid
