#include "worker/controllers/keyframes.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace simloid {
namespace {

std::string At(const std::string& origin, int line) {
  return origin + ":" + std::to_string(line) + ": ";
}

bool ParseNumber(const std::string& token, double* value) {
  if (token.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *value = std::strtod(token.c_str(), &end);
  return errno == 0 && end == token.c_str() + token.size() && std::isfinite(*value);
}

std::string FormatNumber(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

}  // namespace

int AngleToAx12Units(double angle_rad) { return sim::RadToAx12Units(angle_rad); }

double Ax12UnitsToAngle(int units) { return sim::Ax12UnitsToRad(units); }

double QuantizeToAx12(double angle_rad) { return Ax12UnitsToAngle(AngleToAx12Units(angle_rad)); }

Result<KeyframeMotion> ParseKeyframes(const std::string& text, const std::string& origin) {
  KeyframeMotion motion;
  motion.origin = origin;
  KeyframeUnits units = KeyframeUnits::kRadians;
  std::map<std::string, int> index_of;
  struct PendingTransition {
    std::string from, to;
    double seconds;
    int line;
  };
  std::vector<PendingTransition> pending;
  std::string start_name;
  int start_line = 0;

  std::istringstream lines(text);
  std::string raw;
  int line = 0;
  while (std::getline(lines, raw)) {
    ++line;
    if (auto hash = raw.find('#'); hash != std::string::npos) raw.erase(hash);
    std::istringstream words(raw);
    std::vector<std::string> tok;
    for (std::string w; words >> w;) tok.push_back(w);
    if (tok.empty()) continue;
    const std::string& directive = tok[0];
    const std::string where = At(origin, line);

    if (directive == "units") {
      if (tok.size() != 2) return MakeError(where + "expected 'units rad|deg|ax12'");
      if (tok[1] == "rad")
        units = KeyframeUnits::kRadians;
      else if (tok[1] == "deg")
        units = KeyframeUnits::kDegrees;
      else if (tok[1] == "ax12")
        units = KeyframeUnits::kAx12;
      else
        return MakeError(where + "unknown units '" + tok[1] + "', expected rad, deg or ax12");
    } else if (directive == "servos") {
      if (motion.servos_line != 0)
        return MakeError(where + "second 'servos' line (the first is on line " +
                         std::to_string(motion.servos_line) + ")");
      if (!motion.keyframes.empty())
        return MakeError(where + "'servos' must come before the first keyframe");
      if (tok.size() < 2) return MakeError(where + "'servos' names no servo");
      std::set<std::string> seen;
      for (size_t i = 1; i < tok.size(); ++i) {
        if (!seen.insert(tok[i]).second)
          return MakeError(where + "servo '" + tok[i] + "' is listed twice");
        motion.servos.push_back(tok[i]);
      }
      motion.servos_line = line;
    } else if (directive == "keyframe") {
      if (motion.servos_line == 0)
        return MakeError(where + "keyframe before the 'servos' line that names its columns");
      if (tok.size() < 2) return MakeError(where + "keyframe without a name");
      const std::string& name = tok[1];
      if (auto it = index_of.find(name); it != index_of.end())
        return MakeError(where + "keyframe '" + name + "' is already defined on line " +
                         std::to_string(motion.keyframes[it->second].line));
      if (tok.size() - 2 != motion.servos.size())
        return MakeError(where + "keyframe '" + name + "' has " + std::to_string(tok.size() - 2) +
                         " values, expected " + std::to_string(motion.servos.size()) +
                         " (one per servo on line " + std::to_string(motion.servos_line) + ")");
      KeyframeMotion::Keyframe kf{name, {}, line};
      for (size_t i = 2; i < tok.size(); ++i) {
        double v = 0;
        if (!ParseNumber(tok[i], &v))
          return MakeError(where + "value " + std::to_string(i - 1) + " of keyframe '" + name +
                           "' (" + motion.servos[i - 2] + "): expected a number, got '" + tok[i] +
                           "'");
        if (units == KeyframeUnits::kDegrees) {
          v *= std::numbers::pi / 180.0;
        } else if (units == KeyframeUnits::kAx12) {
          if (v != std::floor(v) || v < 0 || v > kAx12MaxUnits)
            return MakeError(where + "value " + std::to_string(i - 1) + " of keyframe '" + name +
                             "' (" + motion.servos[i - 2] +
                             "): expected a whole AX-12 unit 0..1023, got '" + tok[i] + "'");
          v = Ax12UnitsToAngle(static_cast<int>(v));
        }
        kf.angles_rad.push_back(v);
      }
      index_of[name] = static_cast<int>(motion.keyframes.size());
      motion.keyframes.push_back(std::move(kf));
    } else if (directive == "transition") {
      if (tok.size() != 4) return MakeError(where + "expected 'transition FROM TO SECONDS'");
      double seconds = 0;
      if (!ParseNumber(tok[3], &seconds) || !(seconds > 0))
        return MakeError(where + "transition duration: expected seconds > 0, got '" + tok[3] + "'");
      pending.push_back({tok[1], tok[2], seconds, line});
    } else if (directive == "start") {
      if (tok.size() != 2) return MakeError(where + "expected 'start KEYFRAME'");
      if (start_line != 0)
        return MakeError(where + "second 'start' line (the first is on line " +
                         std::to_string(start_line) + ")");
      start_name = tok[1];
      start_line = line;
    } else {
      return MakeError(where + "unknown directive '" + directive +
                       "', expected units, servos, keyframe, transition or start");
    }
  }

  if (motion.keyframes.empty()) return MakeError(origin + ": no keyframes");

  // Transitions and the start may name keyframes defined further down.
  std::vector<int> leaving(motion.keyframes.size(), 0);
  for (const PendingTransition& p : pending) {
    const std::string where = At(origin, p.line);
    auto from = index_of.find(p.from), to = index_of.find(p.to);
    if (from == index_of.end())
      return MakeError(where + "transition from unknown keyframe '" + p.from + "'");
    if (to == index_of.end())
      return MakeError(where + "transition to unknown keyframe '" + p.to + "'");
    if (leaving[from->second] != 0)
      return MakeError(where + "keyframe '" + p.from +
                       "' already has an outgoing transition (line " +
                       std::to_string(leaving[from->second]) +
                       "); the player follows one path, so at most one may leave a keyframe");
    leaving[from->second] = p.line;
    motion.transitions.push_back({from->second, to->second, p.seconds, p.line});
  }
  if (start_line != 0) {
    auto it = index_of.find(start_name);
    if (it == index_of.end())
      return MakeError(At(origin, start_line) + "start at unknown keyframe '" + start_name + "'");
    motion.start = it->second;
  }
  return motion;
}

Result<KeyframeMotion> ReadKeyframeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(path + ": cannot open keyframe file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseKeyframes(buffer.str(), path);
}

std::string FormatKeyframes(const KeyframeMotion& motion, KeyframeUnits units,
                            const std::string& comment) {
  std::ostringstream out;
  out << "# Simloid keyframe motion (format: docs/keyframes.md)\n";
  if (!comment.empty()) {
    std::istringstream lines(comment);
    for (std::string l; std::getline(lines, l);) out << "# " << l << "\n";
  }
  out << "units "
      << (units == KeyframeUnits::kRadians   ? "rad"
          : units == KeyframeUnits::kDegrees ? "deg"
                                             : "ax12")
      << "\nservos";
  for (const std::string& s : motion.servos) out << ' ' << s;
  out << '\n';
  for (const auto& kf : motion.keyframes) {
    out << "keyframe " << kf.name;
    for (double a : kf.angles_rad) {
      out << ' ';
      if (units == KeyframeUnits::kRadians)
        out << FormatNumber(a);
      else if (units == KeyframeUnits::kDegrees)
        out << FormatNumber(a * 180.0 / std::numbers::pi);
      else
        out << AngleToAx12Units(a);
    }
    out << '\n';
  }
  for (const auto& t : motion.transitions) {
    out << "transition " << motion.keyframes[t.from].name << ' ' << motion.keyframes[t.to].name
        << ' ' << FormatNumber(t.seconds) << '\n';
  }
  out << "start " << motion.keyframes[motion.start].name << '\n';
  return out.str();
}

Status WriteKeyframeFile(const std::string& path, const KeyframeMotion& motion, KeyframeUnits units,
                         const std::string& comment) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return MakeError(path + ": cannot write keyframe file");
  out << FormatKeyframes(motion, units, comment);
  out.close();
  if (!out) return MakeError(path + ": write failed");
  return Status::Ok();
}

std::vector<int> KeyframePath(const KeyframeMotion& motion, int* cycle_start) {
  std::vector<int> next(motion.keyframes.size(), -1);
  for (const auto& t : motion.transitions) next[t.from] = t.to;
  std::vector<int> position(motion.keyframes.size(), -1);
  std::vector<int> path;
  *cycle_start = -1;
  for (int k = motion.start; k >= 0; k = next[k]) {
    if (position[k] >= 0) {
      *cycle_start = position[k];
      break;
    }
    position[k] = static_cast<int>(path.size());
    path.push_back(k);
  }
  return path;
}

Result<KeyframePlayer> KeyframePlayer::Create(const KeyframeMotion& motion,
                                              std::span<const std::string> servo_names) {
  if (motion.keyframes.empty()) return MakeError(motion.origin + ": no keyframes");
  std::vector<int> column_servo;
  for (const std::string& name : motion.servos) {
    auto it = std::find(servo_names.begin(), servo_names.end(), name);
    if (it == servo_names.end()) {
      std::string known;
      for (const std::string& s : servo_names) known += (known.empty() ? "" : " ") + s;
      return MakeError(At(motion.origin, motion.servos_line) + "servo '" + name +
                       "' is not in the robot (its servos: " + known + ")");
    }
    column_servo.push_back(static_cast<int>(it - servo_names.begin()));
  }

  KeyframePlayer player;
  for (const auto& kf : motion.keyframes) {
    std::vector<double> pose(servo_names.size(), 0.0);
    for (size_t c = 0; c < column_servo.size(); ++c) pose[column_servo[c]] = kf.angles_rad[c];
    player.poses_.push_back(std::move(pose));
  }

  // Unroll the path into timed segments: a lead-in, then either a loop or a final hold.
  std::vector<double> seconds_from(motion.keyframes.size(), 0.0);
  for (const auto& t : motion.transitions) seconds_from[t.from] = t.seconds;
  int cycle_start = -1;
  const std::vector<int> path = KeyframePath(motion, &cycle_start);
  const size_t lead_in_end = cycle_start >= 0 ? static_cast<size_t>(cycle_start) : path.size() - 1;
  double t = 0;
  for (size_t i = 0; i < lead_in_end; ++i) {
    player.lead_in_.push_back({path[i], path[i + 1], t, seconds_from[path[i]]});
    t += seconds_from[path[i]];
  }
  player.lead_in_seconds_ = t;
  player.hold_ = path.back();
  if (cycle_start >= 0) {
    t = 0;
    for (size_t i = cycle_start; i < path.size(); ++i) {
      const int to = i + 1 < path.size() ? path[i + 1] : path[cycle_start];
      player.cycle_.push_back({path[i], to, t, seconds_from[path[i]]});
      t += seconds_from[path[i]];
    }
    player.cycle_seconds_ = t;
  }
  return player;
}

const KeyframePlayer::Segment& KeyframePlayer::Find(const std::vector<Segment>& segments,
                                                    double t) {
  // The last segment that begins at or before t.
  auto it = std::upper_bound(segments.begin(), segments.end(), t,
                             [](double time, const Segment& s) { return time < s.begin; });
  return it == segments.begin() ? segments.front() : *(it - 1);
}

void KeyframePlayer::Interpolate(const Segment& s, double into, std::span<double> targets) const {
  const double f = std::clamp(into / s.seconds, 0.0, 1.0);
  const auto& a = poses_[s.from];
  const auto& b = poses_[s.to];
  // This form hits both keyframes exactly at f = 0 and f = 1.
  for (size_t i = 0; i < targets.size(); ++i) targets[i] = a[i] * (1.0 - f) + b[i] * f;
}

void KeyframePlayer::Pose(int keyframe, std::span<double> targets) const {
  std::copy(poses_[keyframe].begin(), poses_[keyframe].end(), targets.begin());
}

void KeyframePlayer::Sample(double time, std::span<double> targets) const {
  if (targets.size() != poses_.front().size()) std::abort();  // broken REQUIRES
  const double t = std::max(time, 0.0);
  if (t < lead_in_seconds_) {
    const Segment& s = Find(lead_in_, t);
    Interpolate(s, t - s.begin, targets);
  } else if (!cycle_.empty()) {
    const double into = std::fmod(t - lead_in_seconds_, cycle_seconds_);
    const Segment& s = Find(cycle_, into);
    Interpolate(s, into - s.begin, targets);
  } else {
    Pose(hold_, targets);
  }
}

}  // namespace simloid
