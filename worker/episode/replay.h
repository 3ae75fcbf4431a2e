#pragma once
// Replay data of one episode for the viewers (evo-worker view, evo-ctl report, the web pages):
// the robot's collision boxes once, in link frames, then at a fixed 50 frames per simulated
// second, whatever the physics step, every link's world pose, the foot contacts, each servo's
// target and actual angle and motor torque, and the hip path.
//
// Format (JSON, "format": "simloid-replay", "version": 1): per-frame values are integer series
// in the units of "units" (0.1 mm, 1e-4 quaternion, mrad, mN·m, ms) and delta-coded along time
// (each entry is the change from the previous frame; the first is absolute), so a 25 s episode
// of the 28-link Bioloid is well under 2 MB while the decoder stays a running sum.
// The header's "gait" holds the episode's gait figures (worker/gait/gait_json.h; absent in
// files written before gait figures existed). Series: "t"; "pose"[link][0..6] = x y z qw qx qy qz;
// "hip"[0..2]; "contact"["left"|"right"] (0/1, not delta-coded); "target"/"angle"/"torque"[servo].
//
// Recording only reads the world: fitness bits are the same with and without a recorder.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "proto/setup.pb.h"
#include "worker/episode/episode.h"

namespace simloid {

class EpisodeRunner;

class ReplayRecorder {
 public:
  static constexpr int kFramesPerSecond = 50;

  // Called by RunEpisode: the geometry and the frame at t = 0, then after every step.
  void Begin(EpisodeRunner& runner);
  void AfterStep(EpisodeRunner& runner);
  // The final state, when the episode ended between two frames (an abort, an odd step length).
  void Finish(EpisodeRunner& runner);

  // The whole document; `result` and the identifying fields go into its header.
  void Write(std::ostream& out, const Setup& setup, uint64_t episode_seed,
             const EpisodeResult& result) const;

  size_t frames() const { return t_.size(); }

 private:
  void Record(EpisodeRunner& runner);

  struct LinkShapes {
    std::string name;
    std::string shapes_json;  // array of {"type","size"/"radius"/"length","pos","quat"}
  };
  std::vector<LinkShapes> links_;
  std::vector<std::string> servo_names_;
  std::vector<double> servo_lower_, servo_upper_, servo_torque_limit_;
  std::string floor_json_;
  uint64_t next_frame_ = 0;

  // Quantized, not yet delta-coded.
  std::vector<int64_t> t_;
  std::vector<std::vector<int64_t>> pose_;  // link * 7 + component
  std::vector<std::vector<int64_t>> hip_;   // 3
  std::vector<int8_t> left_, right_;
  std::vector<std::vector<int64_t>> target_, angle_, torque_;  // per servo
  std::vector<double> last_quat_;  // per link * 4: sign continuity keeps the deltas small
};

}  // namespace simloid
