// evo-worker bench: the full episode loop (controller, sensors, servo model, physics) against a
// bare ODE loop over the same bodies, joints and contacts, timed in the same run. Rounds
// alternate between the two so machine noise hits both alike; the best round of each counts.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "common/json_io.h"
#include "common/setup_cli.h"
#include "common/setup_loader.h"
#include "simloid/build_info.h"
#include "worker/cli/commands.h"
#include "worker/episode/episode_runner.h"

namespace simloid::cli {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int RunBench(const BenchOptions& o) {
  int code = 0;
  auto setup = LoadSetupForCommand(o.setup, code);
  if (!setup) return code;
  // The benchmark holds a pose for as long as it measures; no task may end it early.
  setup->mutable_task()->set_episode_seconds(1e3);
  setup->mutable_task()->set_init_seconds(0);
  setup->mutable_task()->set_fall_drop_m(1.0);
  setup->mutable_task()->set_wall_limit_seconds(86400);
  if (setup->task().type() != "stand") setup->mutable_task()->set_type("stand");
  auto model = RobotModelForSetup(*setup);
  if (!model) {
    std::fprintf(stderr, "error: %s\n", model.error().message.c_str());
    return 2;
  }
  std::vector<double> genome;  // pose controller: no genes
  if (setup->controller().type() != "pose" && setup->controller().type() != "keyframe") {
    setup->mutable_controller()->set_type("pose");
  }

  double best_full = 1e300, best_bare = 1e300;
  for (int round = 0; round < o.rounds; ++round) {
    auto runner = EpisodeRunner::Create(*setup, genome, setup->seed());
    if (!runner) {
      std::fprintf(stderr, "error: %s\n", runner.error().message.c_str());
      return 2;
    }
    double t0 = Now();
    for (int i = 0; i < o.steps; ++i) (*runner)->Step();
    best_full = std::min(best_full, Now() - t0);

    auto world = sim::World::Create(*setup, *model, setup->seed());
    if (!world) {
      std::fprintf(stderr, "error: %s\n", world.error().message.c_str());
      return 2;
    }
    t0 = Now();
    for (int i = 0; i < o.steps; ++i) (*world)->StepPhysicsOnly();
    best_bare = std::min(best_bare, Now() - t0);
  }
  double full = o.steps / best_full;
  double bare = o.steps / best_bare;
  double rtf = full * setup->simulation().step_seconds();
  if (o.json) {
    Json v = Json::object();
    v["steps_per_second"] = full;
    v["bare_ode_steps_per_second"] = bare;
    v["ratio"] = full / bare;
    v["real_time_factor"] = rtf;
    v["step_seconds"] = setup->simulation().step_seconds();
    v["solver"] = Simulation::Solver_Name(setup->simulation().solver());
    v["steps_per_round"] = o.steps;
    v["rounds"] = o.rounds;
    v["build_id"] = build::kBuildId;
    std::cout << DumpJson(v) << "\n";
  } else {
    std::printf("full episode loop   %8.0f steps/s (real-time factor %.1f at %.3f s steps)\n", full,
                rtf, setup->simulation().step_seconds());
    std::printf("bare ODE loop       %8.0f steps/s\n", bare);
    std::printf("ratio               %8.3f\n", full / bare);
    std::printf("solver %s, best of %d rounds of %d steps, build %s\n",
                Simulation::Solver_Name(setup->simulation().solver()).c_str(), o.rounds, o.steps,
                build::kBuildId);
  }
  return 0;
}

}  // namespace simloid::cli
