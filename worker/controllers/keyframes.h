#pragma once
// Keyframe-transition motions (§4.1): a directed graph whose nodes are poses (keyframes) and
// whose edges are timed transitions along which every joint angle is interpolated linearly.
// The plain-text file format is documented in docs/keyframes.md; every parse error names
// file:line. AX-12 helpers live here too because the exporter quantizes keyframes to the servo's
// control steps and may write them in servo units.
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "common/status.h"
#include "worker/robot/ax12.h"

namespace simloid {

// One AX-12 position step: 300 degrees over 1024 steps (≈ 0.293°), unit 512 = 0 rad; the same
// header-only constants as the simulator's servo readouts, so a unit means the same everywhere.
inline constexpr double kAx12StepRad = sim::kAx12RadPerUnit;
inline constexpr int kAx12Center = sim::kAx12CenterUnits;
inline constexpr int kAx12MaxUnits = sim::kAx12MaxUnits;

// Nearest unit, clamped to the servo's 0..1023. Simulator convention: units grow with the angle.
int AngleToAx12Units(double angle_rad);
double Ax12UnitsToAngle(int units);
// The angle of the nearest AX-12 step (clamped to the servo's range).
double QuantizeToAx12(double angle_rad);

struct KeyframeMotion {
  struct Keyframe {
    std::string name;
    std::vector<double> angles_rad;  // one per entry of `servos`
    int line = 0;                    // where it was declared (0 = built in code)
  };
  struct Transition {
    int from = 0;  // keyframe indices
    int to = 0;
    double seconds = 0;  // > 0
    int line = 0;
  };

  std::string origin;               // file name used in error messages
  std::vector<std::string> servos;  // the columns of every keyframe
  int servos_line = 0;
  std::vector<Keyframe> keyframes;
  std::vector<Transition> transitions;  // at most one leaves each keyframe
  int start = 0;                        // keyframe played at time 0
};

enum class KeyframeUnits { kRadians, kDegrees, kAx12 };

Result<KeyframeMotion> ParseKeyframes(const std::string& text, const std::string& origin);
Result<KeyframeMotion> ReadKeyframeFile(const std::string& path);
// The file text; values in `units` (kAx12 rounds to whole units, the others round-trip exactly).
std::string FormatKeyframes(const KeyframeMotion& motion, KeyframeUnits units,
                            const std::string& comment = "");
Status WriteKeyframeFile(const std::string& path, const KeyframeMotion& motion, KeyframeUnits units,
                         const std::string& comment = "");

// The keyframes visited from `start` by following transitions. When the walk returns to a
// keyframe already visited, *cycle_start is that keyframe's position in the returned path and
// the motion loops over path[*cycle_start..]; otherwise *cycle_start = -1 and the last keyframe
// is held.
std::vector<int> KeyframePath(const KeyframeMotion& motion, int* cycle_start);

// Plays a motion on a robot: the motion's servos are looked up by name, servos it does not name
// hold 0 rad. Sampling is a pure function of time, so any time may be asked in any order.
class KeyframePlayer {
 public:
  // Fails (naming the file and the line of the `servos` directive) when the motion names a servo
  // the robot lacks.
  static Result<KeyframePlayer> Create(const KeyframeMotion& motion,
                                       std::span<const std::string> servo_names);

  // REQUIRES: targets.size() == servo_names.size() given to Create.
  void Sample(double time, std::span<double> targets) const;

  // Seconds of the lead-in before the loop (or before the final hold), and of one loop (0 if none).
  double lead_in_seconds() const { return lead_in_seconds_; }
  double cycle_seconds() const { return cycle_seconds_; }

 private:
  struct Segment {
    int from, to;  // keyframe indices
    double begin;  // seconds since the segment list's start
    double seconds;
  };
  void Interpolate(const Segment& s, double into, std::span<double> targets) const;
  void Pose(int keyframe, std::span<double> targets) const;
  static const Segment& Find(const std::vector<Segment>& segments, double t);

  std::vector<std::vector<double>> poses_;  // per keyframe, in robot servo order
  std::vector<Segment> lead_in_, cycle_;
  double lead_in_seconds_ = 0, cycle_seconds_ = 0;
  int hold_ = 0;  // keyframe held after the lead-in when there is no cycle
};

}  // namespace simloid
