#include "worker/remote/remote_session.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <span>

#include <google/protobuf/util/json_util.h>

#include "common/seeds.h"
#include "worker/controllers/controller.h"
#include "worker/episode/episode_runner.h"
#include "worker/robot/ax12.h"
#include "worker/tasks/task_registry.h"

namespace simloid::remote {
namespace {

// AX-12 register figures (docs/reference/bioloid.md §2, AX-12A e-Manual control table).
constexpr int kRegisterMax = 1023;
// Present Speed: about 0.111 rpm a unit, magnitude 0..1023 (bit 10 is the direction, sent here
// as the sign).
constexpr double kSpeedRadPerSecondPerUnit = 0.111 * 2 * std::numbers::pi / 60;

// Sensor groups a client can select. The first five are what an in-process controller sees
// (ControllerInputs) or the AX-12 reports; the rest only a simulator knows.
enum Sensor : unsigned {
  kPos = 1u << 0,      // Present Position, AX-12 units
  kSpeed = 1u << 1,    // Present Speed, AX-12 units, signed
  kLoad = 1u << 2,     // Present Load, AX-12 units, signed
  kAcc = 1u << 3,      // acceleration boards, -1..1
  kFeet = 1u << 4,     // foot contacts
  kAngle = 1u << 5,    // privileged: exact joint angles, radians
  kHip = 1u << 6,      // privileged: hip position, metres
  kHeading = 1u << 7,  // privileged: hip yaw, radians
  kGyro = 1u << 8,     // the pelvis gyro's integral (ControllerInputs::heading_rad), radians
};
constexpr unsigned kPrivilegedSensors = kAngle | kHip | kHeading;
constexpr unsigned kDefaultSensors = kPos | kAcc;
struct SensorName {
  const char* name;
  Sensor bit;
};
constexpr SensorName kSensorNames[] = {{"pos", kPos}, {"speed", kSpeed},     {"load", kLoad},
                                       {"acc", kAcc}, {"feet", kFeet},       {"angle", kAngle},
                                       {"hip", kHip}, {"heading", kHeading}, {"gyro", kGyro}};

constexpr const char* kCommands =
    "help info setup reset targets goals torque speed sensors privileged period fitness done quit";

// Answers the runner's Compute calls with what the client sent last; the runner's schedule
// (start pose, init phase, update period) stays the runner's.
class ExternalController : public Controller {
 public:
  ExternalController(const std::vector<double>* targets, double period)
      : targets_(targets), period_(period) {}
  double update_period_seconds() const override { return period_; }
  // The client may ask for `gyro` at any step, and the integral starts at t = 0.
  bool reads_heading() const override { return true; }
  void Compute(const ControllerInputs&, std::span<double> targets) override {
    std::copy(targets_->begin(), targets_->end(), targets.begin());
  }

 private:
  const std::vector<double>* targets_;
  double period_;
};

void AppendNumber(std::string& out, double v) {
  // Shortest text that reads back to the same double: a client sees the simulator's bits.
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

void AppendInt(std::string& out, long v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

template <typename T, typename F>
void AppendList(std::string& out, const char* key, int n, F value_of) {
  out += ' ';
  out += key;
  out += '=';
  for (int i = 0; i < n; ++i) {
    if (i > 0) out += ',';
    if constexpr (std::is_floating_point_v<T>) {
      AppendNumber(out, value_of(i));
    } else {
      AppendInt(out, value_of(i));
    }
  }
}

std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> t;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) t.push_back(line.substr(i, j - i));
    i = j;
  }
  return t;
}

// A token as it may be echoed in an error: bounded and printable.
std::string Quote(std::string_view s) {
  constexpr size_t kMax = 32;
  std::string q = "\"";
  for (size_t i = 0; i < s.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    q += (c >= 0x20 && c < 0x7f && c != '"') ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMax) q += "...";
  return q + "\"";
}

// strtod, not from_chars: an overflowing "1e999" becomes inf (refused as not finite) rather than
// a parse failure, and an underflowing one its nearest double, as in any C or Python client.
bool ParseDouble(std::string_view s, double& v) {
  constexpr size_t kMaxNumberText = 64;
  if (s.empty() || s.size() > kMaxNumberText) return false;
  char buf[kMaxNumberText + 1];
  s.copy(buf, s.size());
  buf[s.size()] = '\0';
  char* end = nullptr;
  v = std::strtod(buf, &end);
  return end == buf + s.size();
}

template <typename Int>
bool ParseInt(std::string_view s, Int& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string SensorList(unsigned mask) {
  std::string s;
  for (const auto& n : kSensorNames) {
    if (!(mask & n.bit)) continue;
    if (!s.empty()) s += ',';
    s += n.name;
  }
  return s.empty() ? "none" : s;
}

std::string Joined(std::span<const std::string> names) {
  std::string s;
  for (const auto& n : names) {
    if (!s.empty()) s += ',';
    s += n;
  }
  return s;
}

std::string NoSpaces(std::string s) {
  for (char& c : s)
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '=') c = '_';
  return s.empty() ? "unnamed" : s;
}

std::string Ok(std::string detail = "") { return detail.empty() ? "ok\n" : "ok " + detail + "\n"; }
std::string Err(const std::string& message) { return "error " + message + "\n"; }

}  // namespace

Result<std::shared_ptr<const RobotInfo>> DescribeRobot(const Setup& setup) {
  if (IsAnalyticTask(setup.task().type())) {
    return MakeError("task.type: \"" + setup.task().type() +
                     "\" is an analytic test function with no robot to control; serve a physics "
                     "task (forward, rightwards, turn, ...)");
  }
  auto info = std::make_shared<RobotInfo>();
  std::vector<double> none;
  auto runner = EpisodeRunner::Create(setup, 0, [&](const Setup&, const sim::World&) {
    return Result<std::unique_ptr<Controller>>(std::make_unique<ExternalController>(&none, 0));
  });
  if (!runner) return runner.error();
  const sim::World& world = (*runner)->world();
  for (const auto& s : world.servos()) {
    info->servo_names.push_back(s.name);
    info->lower.push_back(s.lower);
    info->upper.push_back(s.upper);
  }
  info->accelerometer_values = static_cast<int>(world.accelerometers().size());
  info->step_seconds = setup.simulation().step_seconds();
  const double steps = std::ceil(kBusPeriodSeconds / info->step_seconds - 1e-9);
  info->default_period_seconds = std::max(1.0, steps) * info->step_seconds;
  info->default_episode_seed = EpisodeSeed(setup.seed(), setup.evolution().randomize_episodes(), 0);
  google::protobuf::util::JsonPrintOptions json;
  json.always_print_primitive_fields = true;
  json.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(setup, &info->setup_json, json).ok()) {
    return MakeError("setup: cannot be written as JSON");
  }
  return std::shared_ptr<const RobotInfo>(std::move(info));
}

struct RemoteSession::Impl {
  enum class State { kNone, kStart, kRun, kOver };

  std::shared_ptr<const Setup> setup;
  std::shared_ptr<const RobotInfo> robot;
  std::unique_ptr<EpisodeRunner> runner;
  std::vector<double> targets;  // what the ExternalController answers; held between periods
  std::vector<double> scratch;
  State state = State::kNone;
  unsigned sensors = kDefaultSensors;
  bool privileged = false;
  double period = 0;  // for the next reset
  int num_servos() const { return static_cast<int>(robot->servo_names.size()); }

  std::string StateName() const { return StateName(runner ? runner->result() : EpisodeResult{}); }
  std::string StateName(const EpisodeResult& r) const {
    switch (state) {
      case State::kNone: return "none";
      case State::kStart: return "start";
      case State::kRun: return "run";
      case State::kOver: return r.aborted ? "aborted" : "done";
    }
    return "none";
  }

  void AppendState(std::string& out) const {
    const EpisodeResult r = runner ? runner->result() : EpisodeResult{};
    out += " t=";
    AppendNumber(out, runner ? runner->controller_time() : 0.0);
    out += " state=";
    out += StateName(r);
    if (state == State::kOver && r.aborted) {
      out += " reason=";
      out += r.abort_reason;
    }
    out += " fitness=";
    AppendNumber(out, r.fitness);
  }

  // Readouts a controller in the process would get come from the runner (controller_inputs),
  // so whatever it does to them (quantizing, randomized worlds) the socket does too; the rest
  // from the world.
  std::string Sense() const {
    const sim::World& w = runner->world();
    const ControllerInputs& in = runner->controller_inputs();
    const int n = num_servos();
    std::string out = "sense";
    out.reserve(1024);
    AppendState(out);
    if (sensors & kPos) {
      AppendList<int>(out, "pos", n,
                      [&](int i) { return sim::RadToAx12Units(in.servo_positions_rad[i]); });
    }
    if (sensors & kSpeed) {
      AppendList<int>(out, "speed", n, [&](int i) {
        const long u = std::lround(w.present_speed_rad_s(i) / kSpeedRadPerSecondPerUnit);
        return std::clamp<long>(u, -kRegisterMax, kRegisterMax);
      });
    }
    if (sensors & kLoad) {
      AppendList<int>(out, "load", n,
                      [&](int i) { return std::lround(w.present_load(i) * kRegisterMax); });
    }
    if (sensors & kAcc) {
      const auto acc = in.accelerometers;
      AppendList<double>(out, "acc", static_cast<int>(acc.size()), [&](int i) { return acc[i]; });
    }
    if (sensors & kFeet) {
      AppendList<int>(out, "feet", 2, [&](int i) {
        return static_cast<long>(i == 0 ? in.left_foot_contact : in.right_foot_contact);
      });
    }
    if (sensors & kAngle)
      AppendList<double>(out, "angle", n, [&](int i) { return w.angle_rad(i); });
    if (sensors & kHip) {
      const Eigen::Vector3d hip = w.hip_position();
      AppendList<double>(out, "hip", 3, [&](int i) { return hip[i]; });
    }
    if (sensors & kHeading) {
      const Eigen::Matrix3d r = w.hip_rotation();
      out += " heading=";
      AppendNumber(out, std::atan2(r(1, 0), r(0, 0)));
    }
    if (sensors & kGyro) {
      out += " gyro=";
      AppendNumber(out, in.heading_rad);
    }
    out += '\n';
    return out;
  }

  // Runs physics steps until the runner wants the controller again or the episode ends.
  void Advance() {
    state = State::kRun;
    while (!runner->controller_due()) {
      if (!runner->Step()) {
        state = State::kOver;
        return;
      }
    }
  }

  std::string NeedEpisode(std::string_view command) const {
    if (state == State::kNone) return Err(std::string(command) + ": no episode: send reset first");
    return "";
  }

  // A servo by index (0-based, servo order) or by name; -1 for "all"; -2 when unknown.
  int ServoOf(std::string_view s) const {
    if (s == "all") return -1;
    int index = 0;
    if (ParseInt(s, index)) return index >= 0 && index < num_servos() ? index : -2;
    for (int i = 0; i < num_servos(); ++i)
      if (robot->servo_names[i] == s) return i;
    return -2;
  }

  // Parses `count` register values (0..1023) after the servo argument.
  std::string Registers(std::string_view command, const std::vector<std::string_view>& t,
                        size_t count, int& servo, std::vector<int>& values) const {
    const std::string usage = std::string(command) + ": expected " + std::string(command) +
                              " <servo|all>" +
                              (count == 2 ? " <max_torque> <torque_limit>" : " <units>");
    if (t.size() != count + 2) return Err(usage);
    servo = ServoOf(t[1]);
    if (servo == -2) {
      return Err(std::string(command) + ": unknown servo " + Quote(t[1]) + " (an index 0.." +
                 std::to_string(num_servos() - 1) + ", a name as in info, or all)");
    }
    values.clear();
    for (size_t k = 0; k < count; ++k) {
      int v = 0;
      if (!ParseInt(t[k + 2], v) || v < 0 || v > kRegisterMax) {
        return Err(std::string(command) + ": value " + Quote(t[k + 2]) +
                   " is not an AX-12 register value (an integer 0..1023); nothing changed");
      }
      values.push_back(v);
    }
    return "";
  }

  std::string Targets(const std::vector<std::string_view>& t, bool units) {
    const char* name = units ? "goals" : "targets";
    const int n = num_servos();
    if (static_cast<int>(t.size()) - 1 != n) {
      return Err(std::string(name) + ": expected " + std::to_string(n) +
                 " values (one per servo), got " + std::to_string(t.size() - 1) +
                 "; nothing changed");
    }
    scratch.resize(n);
    int clipped = 0;
    for (int i = 0; i < n; ++i) {
      const std::string_view s = t[i + 1];
      if (units) {
        int u = 0;
        if (!ParseInt(s, u) || u < 0 || u > sim::kAx12MaxUnits) {
          return Err(std::string(name) + ": value " + std::to_string(i) + " " + Quote(s) +
                     " is not an AX-12 goal position (an integer 0..1023); nothing changed");
        }
        scratch[i] = sim::Ax12UnitsToRad(u);
      } else {
        double v = 0;
        if (!ParseDouble(s, v)) {
          return Err(std::string(name) + ": value " + std::to_string(i) + " " + Quote(s) +
                     " is not a number; nothing changed");
        }
        if (!std::isfinite(v)) {
          return Err(std::string(name) + ": value " + std::to_string(i) + " " + Quote(s) +
                     " is not finite; nothing changed");
        }
        scratch[i] = v;
      }
      // The world clamps to the joint stops (as for every in-process controller, so eval and
      // the socket agree); the reply only says how many values that will touch.
      if (scratch[i] < robot->lower[i] || scratch[i] > robot->upper[i]) ++clipped;
    }
    targets = scratch;
    return clipped > 0 ? Ok("clipped=" + std::to_string(clipped)) : Ok();
  }

  std::string Reset(const std::vector<std::string_view>& t) {
    uint64_t seed = robot->default_episode_seed;
    if (t.size() > 2) return Err("reset: expected reset [episode_seed]");
    if (t.size() == 2 && !ParseInt(t[1], seed)) {
      return Err("reset: episode seed " + Quote(t[1]) + " is not an unsigned 64-bit integer");
    }
    targets.assign(num_servos(), 0.0);
    const double p = period;
    auto r = EpisodeRunner::Create(*setup, seed, [&](const Setup&, const sim::World&) {
      return Result<std::unique_ptr<Controller>>(std::make_unique<ExternalController>(&targets, p));
    });
    if (!r) {
      runner.reset();
      state = State::kNone;
      return Err("reset: " + r.error().message);
    }
    runner = std::move(*r);
    runner->set_wall_limit_seconds(0);
    state = State::kStart;
    return Sense();
  }

  std::string Done(const std::vector<std::string_view>& t) {
    if (t.size() != 1) return Err("done: takes no arguments");
    if (auto e = NeedEpisode("done"); !e.empty()) return e;
    if (state == State::kOver)
      return Err("done: episode over (state=" + StateName() + "): send reset");
    if (state == State::kStart) {
      runner->Start();
      Advance();
    } else if (!runner->Step()) {
      state = State::kOver;
    } else {
      Advance();
    }
    return Sense();
  }

  std::string Sensors(const std::vector<std::string_view>& t) {
    if (t.size() == 1) return Ok("sensors=" + SensorList(sensors));
    unsigned mask = 0;
    for (size_t k = 1; k < t.size(); ++k) {
      std::string_view rest = t[k];
      while (!rest.empty()) {
        const size_t comma = rest.find(',');
        const std::string_view g = rest.substr(0, comma);
        rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
        if (g.empty() || g == "none") continue;
        const SensorName* found = nullptr;
        for (const auto& n : kSensorNames)
          if (g == n.name) found = &n;
        if (found == nullptr) {
          return Err("sensors: unknown sensor " + Quote(g) + " (known: " + SensorList(~0u) +
                     "); nothing changed");
        }
        if ((found->bit & kPrivilegedSensors) && !privileged) {
          return Err("sensors: " + std::string(found->name) +
                     " is privileged (the real robot cannot measure it): send privileged on first; "
                     "nothing changed");
        }
        mask |= found->bit;
      }
    }
    sensors = mask;
    return Ok("sensors=" + SensorList(sensors));
  }

  std::string Privileged(const std::vector<std::string_view>& t) {
    if (t.size() != 2 || (t[1] != "on" && t[1] != "off"))
      return Err("privileged: expected privileged on|off");
    privileged = t[1] == "on";
    if (!privileged) {
      sensors &= ~kPrivilegedSensors;
      period = std::max(period, robot->default_period_seconds);
    }
    return Ok("privileged=" + std::string(privileged ? "1" : "0") +
              " sensors=" + SensorList(sensors) + " period=" + PeriodText());
  }

  std::string PeriodText() const {
    std::string s;
    AppendNumber(s, period);
    return s;
  }

  std::string Period(const std::vector<std::string_view>& t) {
    if (t.size() == 1) return Ok("period=" + PeriodText());
    double p = 0;
    if (t.size() != 2 || !ParseDouble(t[1], p) || !std::isfinite(p) || !(p > 0)) {
      return Err("period: expected period <seconds>, a positive multiple of the physics step " +
                 std::to_string(robot->step_seconds));
    }
    const double steps = std::round(p / robot->step_seconds);
    if (steps < 1 || steps > 1e6 || std::abs(steps * robot->step_seconds - p) > 1e-9 * p) {
      return Err("period: " + Quote(t[1]) + " s is not a multiple of the physics step " +
                 std::to_string(robot->step_seconds) + " s");
    }
    const double actual = steps * robot->step_seconds;
    if (!privileged && actual < robot->default_period_seconds - 1e-12) {
      return Err("period: " + Quote(t[1]) +
                 " s is faster than the robot's servo bus (100 Hz, thesis §2.1): send privileged "
                 "on first");
    }
    period = actual;
    return Ok("period=" + PeriodText() + " from_next_reset");
  }

  std::string Fitness(const std::vector<std::string_view>& t) const {
    if (t.size() != 1) return Err("fitness: takes no arguments");
    std::string out = "fitness";
    AppendState(out);
    out += '\n';
    return out;
  }

  std::string Info() const {
    std::string out = "info version=" + std::to_string(kProtocolVersion) +
                      " servos=" + std::to_string(num_servos()) +
                      " names=" + Joined(robot->servo_names);
    AppendList<double>(out, "lower", num_servos(), [&](int i) { return robot->lower[i]; });
    AppendList<double>(out, "upper", num_servos(), [&](int i) { return robot->upper[i]; });
    out += " accels=" + std::to_string(robot->accelerometer_values) + " step=";
    AppendNumber(out, robot->step_seconds);
    out += " period=" + PeriodText() + " privileged=" + (privileged ? "1" : "0") +
           " sensors=" + SensorList(sensors) +
           " seed=" + std::to_string(robot->default_episode_seed) + "\n";
    return out;
  }
};

RemoteSession::RemoteSession(std::shared_ptr<const Setup> setup,
                             std::shared_ptr<const RobotInfo> robot)
    : impl_(std::make_unique<Impl>()) {
  impl_->setup = std::move(setup);
  impl_->robot = std::move(robot);
  impl_->period = impl_->robot->default_period_seconds;
}

RemoteSession::~RemoteSession() = default;

std::string RemoteSession::Greeting() const {
  const Impl& im = *impl_;
  std::string out = "simloid-tcp " + std::to_string(kProtocolVersion) +
                    " setup=" + NoSpaces(im.setup->name()) +
                    " servos=" + std::to_string(im.num_servos()) +
                    " accels=" + std::to_string(im.robot->accelerometer_values) + " step=";
  AppendNumber(out, im.robot->step_seconds);
  out += " period=" + im.PeriodText() + " sensors=" + SensorList(im.sensors) + "\n";
  return out;
}

bool RemoteSession::Handle(std::string_view line, std::string& out) {
  Impl& im = *impl_;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  const std::vector<std::string_view> t = Tokens(line);
  if (t.empty()) {
    out += Err(std::string("empty line (commands: ") + kCommands + ")");
    return true;
  }
  const std::string_view c = t[0];
  if (c == "done") {
    out += im.Done(t);
  } else if (c == "targets" || c == "goals") {
    if (auto e = im.NeedEpisode(c); !e.empty()) {
      out += e;
    } else if (im.state == Impl::State::kOver) {
      out += Err(std::string(c) + ": episode over: send reset");
    } else {
      out += im.Targets(t, c == "goals");
    }
  } else if (c == "torque" || c == "speed") {
    int servo = 0;
    std::vector<int> v;
    if (auto e = im.NeedEpisode(c); !e.empty()) {
      out += e;
    } else if (auto bad = im.Registers(c, t, c == "torque" ? 2 : 1, servo, v); !bad.empty()) {
      out += bad;
    } else {
      sim::World& w = im.runner->world();
      for (int i = 0; i < im.num_servos(); ++i) {
        if (servo >= 0 && i != servo) continue;
        if (c == "torque") {
          w.SetTorqueRegisters(i, v[0], v[1]);
        } else {
          w.SetMovingSpeedRegister(i, v[0]);
        }
      }
      out += Ok();
    }
  } else if (c == "reset") {
    out += im.Reset(t);
  } else if (c == "sensors") {
    out += im.Sensors(t);
  } else if (c == "privileged") {
    out += im.Privileged(t);
  } else if (c == "period") {
    out += im.Period(t);
  } else if (c == "fitness") {
    out += im.Fitness(t);
  } else if (c == "info") {
    out += t.size() == 1 ? im.Info() : Err("info: takes no arguments");
  } else if (c == "setup") {
    out +=
        t.size() == 1 ? "setup " + im.robot->setup_json + "\n" : Err("setup: takes no arguments");
  } else if (c == "help") {
    out += Ok(std::string("commands: ") + kCommands + " (docs/tcp-control.md)");
  } else if (c == "quit") {
    out += "bye\n";
    return false;
  } else {
    out += Err("unknown command " + Quote(c) + " (commands: " + kCommands + ")");
  }
  return true;
}

}  // namespace simloid::remote
