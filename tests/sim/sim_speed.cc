// sim_speed [field.path=value]...: stands the Bioloid in the zero pose and reports the steps
// per second of World::Step() and of World::StepPhysicsOnly() in the same process, plus how
// far the hip moved: the numbers behind the README's performance contract and the defaults.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "common/setup_loader.h"
#include "worker/sim/world.h"

using simloid::sim::World;

namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Run {
  double steps_per_second = 0;
  double cpu_steps_per_second = 0;  // immune to the other users of a shared machine
  double hip_drift = 0;
  double hip_drop = 0;
  bool unstable = false;
};

Run Stand(const simloid::Setup& setup, std::shared_ptr<const simloid::sim::RobotModel> model,
          int steps, bool physics_only) {
  auto w = World::Create(setup, model, setup.seed());
  if (!w) {
    std::fprintf(stderr, "%s\n", w.error().message.c_str());
    std::exit(2);
  }
  World& world = **w;
  std::vector<double> zeros(world.num_servos(), 0.0);
  world.SetTargets(zeros);
  const Eigen::Vector3d start = world.hip_position();
  // One full step first so the motors hold their targets in both variants.
  world.Step();
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = CpuSeconds();
  for (int i = 0; i < steps; ++i) {
    if (physics_only) {
      world.StepPhysicsOnly();
    } else {
      world.Step();
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = CpuSeconds() - c0;
  Run r;
  r.steps_per_second = steps / wall;
  r.cpu_steps_per_second = steps / cpu;
  r.hip_drift = (world.hip_position() - start).norm();
  r.hip_drop = start.z() - world.hip_position().z();
  r.unstable = world.Unstable();
  if (std::getenv("SIM_SPEED_LOADS")) {
    for (int i = 0; i < world.num_servos(); ++i) {
      std::printf("  %-18s load %+.3f angle %+.4f\n", world.servo_names()[i].c_str(),
                  world.present_load(i), world.angle_rad(i));
    }
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  simloid::Setup setup = simloid::DefaultSetup();
  int steps = 2500;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("steps=", 0) == 0) {
      steps = std::stoi(a.substr(6));
      continue;
    }
    if (auto st = simloid::ApplyOverride(setup, a); !st) {
      std::fprintf(stderr, "%s\n", st.error().message.c_str());
      return 2;
    }
  }
  const std::string path = simloid::ResolveModelPath(setup.robot().model());
  auto model = simloid::sim::LoadRobotModel(path);
  if (!model) {
    std::fprintf(stderr, "%s\n", model.error().message.c_str());
    return 2;
  }
  {
    auto w = World::Create(setup, *model, 1);
    std::printf("bodies %d geoms %d servos %d boards %d\n", (*w)->num_bodies(), (*w)->num_geoms(),
                (*w)->num_servos(), (*w)->num_accelerometer_boards());
  }
  // Interleave so both variants see the same machine load.
  Run full{}, bare{};
  for (int rep = 0; rep < 3; ++rep) {
    Run f = Stand(setup, *model, steps, false);
    Run b = Stand(setup, *model, steps, true);
    if (f.cpu_steps_per_second > full.cpu_steps_per_second) full = f;
    if (b.cpu_steps_per_second > bare.cpu_steps_per_second) bare = b;
  }
  std::printf("Step()            %8.0f steps/s CPU %8.0f wall  hip drift %.4f m drop %.4f m%s\n",
              full.cpu_steps_per_second, full.steps_per_second, full.hip_drift, full.hip_drop,
              full.unstable ? " UNSTABLE" : "");
  std::printf("StepPhysicsOnly() %8.0f steps/s CPU %8.0f wall  hip drift %.4f m drop %.4f m%s\n",
              bare.cpu_steps_per_second, bare.steps_per_second, bare.hip_drift, bare.hip_drop,
              bare.unstable ? " UNSTABLE" : "");
  std::printf("ratio             %8.3f CPU %8.3f wall  (%d steps of %.4f s, best of 3)\n",
              full.cpu_steps_per_second / bare.cpu_steps_per_second,
              full.steps_per_second / bare.steps_per_second, steps,
              setup.simulation().step_seconds());
  return 0;
}
