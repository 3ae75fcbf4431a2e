#include "worker/episode/replay.h"

#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

#include "common/json_io.h"
#include "common/setup_loader.h"
#include "simloid/build_info.h"
#include "worker/episode/episode_runner.h"
#include "worker/gait/gait_json.h"

namespace simloid {

namespace {

// Quantization steps (the "units" header). 0.1 mm and 1e-4 (about 0.01 degrees of rotation)
// are below what a screen shows; mrad is finer than the AX-12's 5.1 mrad position steps.
constexpr double kPositionUnit = 1e-4;
constexpr double kQuaternionUnit = 1e-4;
constexpr double kAngleUnit = 1e-3;
constexpr double kTorqueUnit = 1e-3;
constexpr double kTimeUnit = 1e-3;

int64_t Quantize(double v, double unit) {
  if (!std::isfinite(v)) return 0;
  return static_cast<int64_t>(std::llround(v / unit));
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", std::isfinite(v) ? v : 0.0);
  return buf;
}

std::string Vec(const Eigen::Vector3d& v) {
  return "[" + Num(v.x()) + "," + Num(v.y()) + "," + Num(v.z()) + "]";
}

std::string Quat(const Eigen::Quaterniond& q) {
  return "[" + Num(q.w()) + "," + Num(q.x()) + "," + Num(q.y()) + "," + Num(q.z()) + "]";
}

void WriteDeltas(std::ostream& out, const std::vector<int64_t>& series) {
  out << '[';
  int64_t last = 0;
  for (size_t i = 0; i < series.size(); ++i) {
    if (i) out << ',';
    out << series[i] - last;
    last = series[i];
  }
  out << ']';
}

void WriteSeriesList(std::ostream& out, const std::vector<std::vector<int64_t>>& list) {
  out << '[';
  for (size_t i = 0; i < list.size(); ++i) {
    if (i) out << ',';
    WriteDeltas(out, list[i]);
  }
  out << ']';
}

void WriteFlags(std::ostream& out, const std::vector<int8_t>& flags) {
  out << '[';
  for (size_t i = 0; i < flags.size(); ++i) out << (i ? "," : "") << static_cast<int>(flags[i]);
  out << ']';
}

std::string ShapeJson(const sim::Shape& s) {
  std::string j = "{";
  switch (s.type) {
    case sim::Shape::Type::kBox: j += "\"type\":\"box\",\"size\":" + Vec(s.size); break;
    case sim::Shape::Type::kCylinder:
      j += "\"type\":\"cylinder\",\"radius\":" + Num(s.radius) + ",\"length\":" + Num(s.length);
      break;
    case sim::Shape::Type::kSphere: j += "\"type\":\"sphere\",\"radius\":" + Num(s.radius); break;
  }
  j += ",\"pos\":" + Vec(s.origin.translation());
  j += ",\"quat\":" + Quat(Eigen::Quaterniond(s.origin.rotation()));
  return j + "}";
}

}  // namespace

void ReplayRecorder::Begin(EpisodeRunner& runner) {
  const sim::World& w = runner.world();
  const sim::RobotModel& m = w.model();
  links_.clear();
  for (const auto& link : m.links()) {
    std::string shapes = "[";
    for (size_t i = 0; i < link.collisions.size(); ++i)
      shapes += (i ? "," : "") + ShapeJson(link.collisions[i]);
    links_.push_back({link.name, shapes + "]"});
  }
  for (int i = 0; i < w.num_servos(); ++i) {
    servo_names_.push_back(w.servos()[i].name);
    servo_lower_.push_back(w.servos()[i].lower);
    servo_upper_.push_back(w.servos()[i].upper);
    servo_torque_limit_.push_back(w.motor_torque_limit(i));
  }
  floor_json_ = "[";
  for (size_t i = 0; i < w.floor_boxes().size(); ++i) {
    const auto& b = w.floor_boxes()[i];
    floor_json_ += (i ? "," : "") + std::string("{\"center\":") + Vec(b.center) +
                   ",\"size\":" + Vec(b.size) + ",\"yaw\":" + Num(b.yaw) + "}";
  }
  floor_json_ += "]";
  pose_.assign(links_.size() * 7, {});
  hip_.assign(3, {});
  target_.assign(servo_names_.size(), {});
  angle_.assign(servo_names_.size(), {});
  torque_.assign(servo_names_.size(), {});
  last_quat_.assign(links_.size() * 4, 0.0);
  next_frame_ = 0;
  Record(runner);
}

void ReplayRecorder::AfterStep(EpisodeRunner& runner) {
  // Frame k is taken at the first step at or after k/50 s: the frame rate stays 50 fps for any
  // step length, and the stored time says exactly when each frame was taken.
  const double time = runner.world().time();
  if (time + 1e-9 >= static_cast<double>(next_frame_) / kFramesPerSecond) Record(runner);
}

void ReplayRecorder::Finish(EpisodeRunner& runner) {
  if (t_.empty() || t_.back() != Quantize(runner.world().time(), kTimeUnit)) Record(runner);
}

void ReplayRecorder::Record(EpisodeRunner& runner) {
  const sim::World& w = runner.world();
  const double time = w.time();
  while (static_cast<double>(next_frame_) / kFramesPerSecond <= time + 1e-9) ++next_frame_;
  t_.push_back(Quantize(time, kTimeUnit));
  for (size_t l = 0; l < links_.size(); ++l) {
    const Eigen::Isometry3d pose = w.link_pose(static_cast<int>(l));
    Eigen::Quaterniond q(pose.rotation());
    double* last = &last_quat_[l * 4];
    if (q.w() * last[0] + q.x() * last[1] + q.y() * last[2] + q.z() * last[3] < 0)
      q.coeffs() = -q.coeffs();
    last[0] = q.w(), last[1] = q.x(), last[2] = q.y(), last[3] = q.z();
    const Eigen::Vector3d p = pose.translation();
    const double values[7] = {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
    for (int k = 0; k < 7; ++k)
      pose_[l * 7 + k].push_back(Quantize(values[k], k < 3 ? kPositionUnit : kQuaternionUnit));
  }
  const Eigen::Vector3d hip = w.hip_position();
  for (int k = 0; k < 3; ++k) hip_[k].push_back(Quantize(hip[k], kPositionUnit));
  left_.push_back(w.left_foot_contact() ? 1 : 0);
  right_.push_back(w.right_foot_contact() ? 1 : 0);
  for (size_t i = 0; i < servo_names_.size(); ++i) {
    const int s = static_cast<int>(i);
    target_[i].push_back(Quantize(w.target_rad(s), kAngleUnit));
    angle_[i].push_back(Quantize(w.angle_rad(s), kAngleUnit));
    torque_[i].push_back(Quantize(w.present_load(s) * w.motor_torque_limit(s), kTorqueUnit));
  }
}

void ReplayRecorder::Write(std::ostream& out, const Setup& setup, uint64_t episode_seed,
                           const EpisodeResult& result) const {
  Json header = Json::object();
  header["setup"] = setup.name();
  header["setup_hash"] = SetupHash(setup);
  header["task"] = setup.task().type();
  header["controller"] = setup.controller().type();
  // A decimal string: viewer/assets/replay.js reads it, and JavaScript rounds above 2^53.
  header["episode_seed"] = std::to_string(episode_seed);
  header["build_id"] = build::kBuildId;
  header["fps"] = kFramesPerSecond;
  header["step_seconds"] = setup.simulation().step_seconds();
  header["init_seconds"] = setup.task().init_seconds();
  header["episode_seconds"] = setup.task().episode_seconds();
  Json r = Json::object();
  r["fitness"] = result.fitness;
  r["sim_seconds"] = result.sim_seconds;
  r["steps"] = result.steps;
  r["aborted"] = result.aborted;
  r["abort_reason"] = result.abort_reason;
  r["wall_seconds"] = result.wall_seconds;
  header["result"] = r;
  // Added within version 1: readers of older files find no "gait" and go on.
  header["gait"] = gait::GaitFiguresJson(result.gait);
  Json units = Json::object();
  units["position"] = kPositionUnit;
  units["quaternion"] = kQuaternionUnit;
  units["angle"] = kAngleUnit;
  units["torque"] = kTorqueUnit;
  units["time"] = kTimeUnit;
  header["units"] = units;
  // The header's members, then the large arrays written directly (no tree of 300,000 values).
  std::string head = DumpJson(header, -1);
  head.pop_back();  // the closing brace
  out << "{\"format\":\"simloid-replay\",\"version\":1," << head.substr(1);
  out << ",\"frames\":" << t_.size();
  out << ",\"links\":[";
  for (size_t l = 0; l < links_.size(); ++l)
    out << (l ? "," : "") << "{\"name\":" << DumpJson(Json(links_[l].name), -1)
        << ",\"shapes\":" << links_[l].shapes_json << "}";
  out << "],\"servos\":[";
  for (size_t i = 0; i < servo_names_.size(); ++i)
    out << (i ? "," : "") << "{\"name\":" << DumpJson(Json(servo_names_[i]), -1)
        << ",\"lower\":" << Num(servo_lower_[i]) << ",\"upper\":" << Num(servo_upper_[i])
        << ",\"torque_limit\":" << Num(servo_torque_limit_[i]) << "}";
  out << "],\"floor_boxes\":" << floor_json_;
  out << ",\"t\":";
  WriteDeltas(out, t_);
  out << ",\"pose\":[";
  for (size_t l = 0; l < links_.size(); ++l) {
    if (l) out << ',';
    out << '[';
    for (int k = 0; k < 7; ++k) {
      if (k) out << ',';
      WriteDeltas(out, pose_[l * 7 + k]);
    }
    out << ']';
  }
  out << "],\"hip\":";
  WriteSeriesList(out, hip_);
  out << ",\"contact\":{\"left\":";
  WriteFlags(out, left_);
  out << ",\"right\":";
  WriteFlags(out, right_);
  out << "},\"target\":";
  WriteSeriesList(out, target_);
  out << ",\"angle\":";
  WriteSeriesList(out, angle_);
  out << ",\"torque\":";
  WriteSeriesList(out, torque_);
  out << "}\n";
}

}  // namespace simloid
