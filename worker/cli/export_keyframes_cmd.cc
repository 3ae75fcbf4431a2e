// evo-worker export-keyframes: record a controller's targets as keyframes for the real robot
// (§5.2): a keyframe file that the keyframe controller plays back in the simulator, or a
// RoboPlus Motion (.mtn) file for Robotis' tools.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "common/setup_cli.h"
#include "common/setup_loader.h"
#include "worker/cli/commands.h"
#include "worker/controllers/controller_registry.h"
#include "worker/controllers/keyframe_export.h"
#include "worker/controllers/sine_controller.h"
#include "worker/robot/robot_model.h"
#include "worker/robot/setup_model.h"

namespace simloid::cli {
int RunExport(const ExportOptions& o) {
  int code = 0;
  auto setup = LoadSetupForCommand(o.setup, code);
  if (!setup) return code;
  if (o.format != "keyframes" && o.format != "mtn")
    return Fail("--format: expected keyframes or mtn, got '" + o.format + "'");
  if (!(o.hz > 0) || o.hz > 1000) return Fail("--hz: expected 0 < hz <= 1000");
  if (o.seconds < 0) return Fail("--seconds: expected >= 0");

  // Keyframes replay a pattern open loop. A steered gait without its gyro loop is another gait:
  // forward-sine-n2-steer with its gains at 0 leaves the line in 19 of the 20 suite worlds.
  if (setup->controller().type() == "sine" && setup->controller().sine().steer_size() > 0)
    return Fail(o.setup.path +
                ": controller.sine.steer: a steered gait reads its pelvis gyro "
                "every step, and keyframes would play it open loop, which is another gait; "
                "export an open-loop gait (a setup without steer), or drive the steered one "
                "over `evo-worker serve`");
  auto model = sim::LoadSetupRobotModel(setup->robot().model());
  if (!model) return Fail(model.error().message);
  std::vector<std::string> names;
  RecordOptions record;
  for (const sim::Servo& s : (*model)->servos()) {
    names.push_back(s.name);
    // The real servo would stop at the joint's limit too; recording beyond it helps no one.
    record.limits.emplace_back(s.lower, s.upper);
  }

  auto layout = DescribeGenome(*setup, names);
  if (!layout) return Fail(layout.error().message);
  auto read = ReadGenomeForLayout(*layout, setup->controller().type(), o.genome_path);
  if (!read) return Fail(read.error().message);
  const std::vector<double> genome = std::move(*read);

  record.hz = o.hz;
  record.period = o.period;
  record.seconds = o.seconds > 0 ? o.seconds : setup->task().episode_seconds();
  // A sine gait's full step is exact; other controllers' periods are measured.
  if (o.period && setup->controller().type() == "sine")
    record.period_seconds = 1.0 / SineFrequencyHz(setup->controller().sine(), genome[0]);

  const Setup& s = *setup;
  auto make = [&s, &names, &genome] { return CreateController(s, names, genome); };
  auto motion = RecordKeyframes(make, names, record);
  if (!motion) return Fail(motion.error().message);

  std::string comment = "exported from setup '" + setup->name() + "'" +
                        (o.genome_path.empty() ? "" : ", genome " + o.genome_path) + " at " +
                        std::to_string(o.hz) + " Hz" + (o.period ? ", one period as a loop" : "");
  std::string text;
  if (o.format == "keyframes") {
    text = FormatKeyframes(*motion, KeyframeUnits::kAx12, comment);
  } else {
    MtnOptions mtn;
    mtn.intro_seconds = std::clamp(setup->task().init_seconds(), 0.072, 2.04);
    mtn.directions = DefaultMtnDirections(names);
    for (const std::string& name : o.invert) {
      auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end()) return Fail("--invert: unknown servo '" + name + "'");
      mtn.directions[it - names.begin()] *= -1;
    }
    auto file = FormatMtn(*motion, names, mtn);
    if (!file) return Fail(file.error().message);
    for (const std::string& w : file->warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    text = std::move(file->text);
  }

  std::ofstream out(o.out_path, std::ios::binary | std::ios::trunc);
  if (!out) return Fail(o.out_path + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) return Fail(o.out_path + ": write failed");
  std::printf("wrote %s: %zu keyframes%s\n", o.out_path.c_str(), motion->keyframes.size(),
              o.period ? " in a loop" : "");
  return 0;
}

}  // namespace simloid::cli
