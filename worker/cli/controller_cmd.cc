// evo-worker controller: a controller's target angles over time without physics (the servos are
// taken to reach their targets, feet never touch down), one row per controller update.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/setup_cli.h"
#include "worker/cli/commands.h"
#include "worker/controllers/controller_registry.h"

namespace simloid::cli {
int RunController(const ControllerOptions& o) {
  int code = 0;
  auto setup = LoadSetupForCommand(o.setup, code);
  if (!setup) return code;
  if (!(o.seconds >= 0) || !std::isfinite(o.seconds))
    return Fail("--seconds: expected a duration >= 0, got " + std::to_string(o.seconds));
  auto names = ServoNamesForSetup(*setup);
  if (!names) return Fail(names.error().message);
  auto layout = DescribeGenome(*setup, *names);
  if (!layout) return Fail(layout.error().message);

  // Without --genome the controller's own initial values play, as in `evo-worker eval`.
  auto genome = ReadGenomeForLayout(*layout, setup->controller().type(), o.genome_path);
  if (!genome) return Fail(genome.error().message);
  auto controller = CreateController(*setup, *names, *genome);
  if (!controller) return Fail(controller.error().message);

  // A heading-feedback controller would read a gyro that only exists with physics; said on stderr
  // so the CSV on stdout stays clean, and so nobody mistakes these rows for what the robot plays.
  if ((*controller)->reads_heading())
    std::fprintf(stderr,
                 "note: %s reads the pelvis gyro's heading (controller.sine.steer); without "
                 "physics it reads 0 here, so these are the open-loop targets, not what the "
                 "robot plays (evo-worker view shows the episode)\n",
                 o.setup.path.c_str());
  const double period = (*controller)->update_period_seconds() > 0
                            ? (*controller)->update_period_seconds()
                            : setup->simulation().step_seconds();
  // Rows at exact multiples of the period; the slack keeps 2.0 / 0.05 from losing its last row.
  const auto rows = static_cast<uint64_t>(std::floor(o.seconds / period + 1e-9)) + 1;

  // CSV carries full precision for scripts; the table is for reading.
  if (o.csv) {
    std::printf("t");
    for (const std::string& n : *names) std::printf(",%s", n.c_str());
  } else {
    std::printf("%10s", "t");
    for (const std::string& n : *names) std::printf(" %16s", n.c_str());
  }
  std::printf("\n");
  std::vector<double> targets(names->size(), 0.0), positions(names->size(), 0.0);
  for (uint64_t k = 0; k < rows; ++k) {
    ControllerInputs inputs;
    inputs.time = static_cast<double>(k) * period;
    inputs.servo_positions_rad = positions;
    (*controller)->Compute(inputs, targets);
    positions = targets;
    if (o.csv) {
      std::printf("%.17g", inputs.time);
      for (double v : targets) std::printf(",%.17g", v);
    } else {
      std::printf("%10.4f", inputs.time);
      for (double v : targets) std::printf(" %16.6f", v);
    }
    std::printf("\n");
  }
  return 0;
}

}  // namespace simloid::cli
