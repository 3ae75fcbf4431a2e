#pragma once
// Drives one episode of evo-worker serve with an in-process controller running on the client
// side: each sense line becomes the controller's inputs (as ControllerInputs would hold them),
// its targets go back with `done`. What the tests compare with `eval`, and the benchmark's
// client that answers at once.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/genome/genome_layout.h"
#include "proto/setup.pb.h"
#include "tests/remote/line_client.h"
#include "worker/controllers/controller.h"
#include "worker/controllers/controller_registry.h"
#include "worker/robot/ax12.h"

namespace simloid::testing {

struct DrivenEpisode {
  std::string final_line;          // the last sense line (state done or aborted)
  std::vector<std::string> lines;  // every sense line, when asked for
  long decisions = 0;              // sense lines answered
  std::string failure;             // non-empty when the protocol went wrong
};

// REQUIRES: the client has read the greeting; the session's sensors include pos, acc and feet
// when the controller reads them.
inline DrivenEpisode DriveEpisode(LineClient& client, const Setup& setup,
                                  std::span<const std::string> servo_names,
                                  std::span<const double> genome, const std::string& reset_line,
                                  bool keep_lines = false) {
  DrivenEpisode d;
  auto made = CreateController(setup, servo_names, genome);
  if (!made) {
    d.failure = made.error().message;
    return d;
  }
  Controller& controller = **made;
  std::vector<double> targets(servo_names.size()), positions(servo_names.size()), acc;
  std::string line = client.Ask(reset_line);
  std::string command;
  for (;;) {
    if (line.rfind("sense ", 0) != 0) {
      d.failure = "expected a sense line, got: " + line;
      return d;
    }
    if (keep_lines) d.lines.push_back(line);
    auto f = Fields(line);
    if (f["state"] == "done" || f["state"] == "aborted") {
      d.final_line = line;
      return d;
    }
    ControllerInputs in;
    in.time = Number(f["t"]);
    if (f.count("pos")) {
      auto units = Numbers(f["pos"]);
      for (size_t i = 0; i < units.size() && i < positions.size(); ++i)
        positions[i] = sim::Ax12UnitsToRad(static_cast<int>(units[i]));
    }
    in.servo_positions_rad = positions;
    if (f.count("acc")) acc = Numbers(f["acc"]);
    in.accelerometers = acc;
    if (f.count("feet")) {
      auto feet = Numbers(f["feet"]);
      in.left_foot_contact = feet.size() == 2 && feet[0] != 0;
      in.right_foot_contact = feet.size() == 2 && feet[1] != 0;
    }
    controller.Compute(in, targets);
    command = "targets";
    for (double v : targets) command += " " + Text(v);
    command += "\ndone\n";
    ++d.decisions;
    if (!client.Send(command)) {
      d.failure = "send failed";
      return d;
    }
    auto ok = client.ReadLine();
    if (!ok || ok->rfind("ok", 0) != 0) {
      d.failure = "targets refused: " + ok.value_or("<no reply>");
      return d;
    }
    auto next = client.ReadLine();
    if (!next) {
      d.failure = "no sense line after done";
      return d;
    }
    line = *next;
  }
}

}  // namespace simloid::testing
