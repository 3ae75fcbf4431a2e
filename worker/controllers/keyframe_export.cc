#include "worker/controllers/keyframe_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace simloid {
namespace {

// RoboPlus Motion limits (bioloid.md §3.1).
constexpr double kMtnTick = 0.008;  // seconds per time unit of a step
constexpr long kMtnMinTicks = 9;    // 0.072 s
constexpr long kMtnMaxTicks = 255;  // 2.04 s
constexpr int kMtnPages = 255;
constexpr int kMtnStepsPerPage = 7;
constexpr int kMtnIds = 26;
// Robotis' own walking pages use inertial force 5 (bioloid.md §3.2): a recorded trajectory is
// dense already and should not be smoothed further. Softness 5 is the default level.
constexpr int kMtnInertialForce = 5;
constexpr int kMtnCompliance = 5;
// Sample times are multiples of 1/hz only up to rounding.
constexpr double kTimeSlack = 1e-9;

Result<std::vector<double>> Sample(Controller& controller, size_t num_servos, double t,
                                   std::vector<double>& previous) {
  std::vector<double> targets(num_servos, 0.0);
  ControllerInputs inputs;
  inputs.time = t;
  // Without physics the servos are taken to reach their targets.
  inputs.servo_positions_rad = previous;
  controller.Compute(inputs, targets);
  for (double v : targets)
    if (!std::isfinite(v))
      return MakeError("controller produced a non-finite target at t = " + std::to_string(t) +
                       " s");
  previous = targets;
  return targets;
}

std::vector<double> Quantized(std::vector<double> angles, const RecordOptions& options) {
  for (size_t i = 0; i < angles.size(); ++i) {
    if (i < options.limits.size())
      angles[i] = std::clamp(angles[i], options.limits[i].first, options.limits[i].second);
    angles[i] = QuantizeToAx12(angles[i]);
  }
  return angles;
}

std::string KeyframeName(size_t i) {
  char buffer[24];
  std::snprintf(buffer, sizeof buffer, "k%04zu", i);
  return buffer;
}

}  // namespace

Result<std::pair<double, double>> EstimatePeriod(const ControllerMaker& make, size_t num_servos,
                                                 double seconds, double dt) {
  auto controller = make();
  if (!controller.ok()) return controller.error();
  const auto samples = static_cast<size_t>(std::floor(seconds / dt + kTimeSlack)) + 1;
  std::vector<std::vector<double>> trajectory;
  std::vector<double> previous(num_servos, 0.0);
  for (size_t k = 0; k < samples; ++k) {
    auto targets = Sample(**controller, num_servos, k * dt, previous);
    if (!targets.ok()) return targets.error();
    trajectory.push_back(std::move(targets).value());
  }

  // The first half holds the oscillator's transient (figure 4.8: ~100 net updates).
  const size_t begin = samples / 2;
  size_t best = 0;
  double best_variance = -1, best_mean = 0;
  for (size_t s = 0; s < num_servos; ++s) {
    double sum = 0, sum2 = 0;
    for (size_t k = begin; k < samples; ++k) {
      sum += trajectory[k][s];
      sum2 += trajectory[k][s] * trajectory[k][s];
    }
    const double n = static_cast<double>(samples - begin);
    const double variance = sum2 / n - (sum / n) * (sum / n);
    if (variance > best_variance) {
      best_variance = variance;
      best = s;
      best_mean = sum / n;
    }
  }
  if (!(best_variance > 1e-12))
    return MakeError("no motion to take a period from: every target is constant");

  std::vector<double> crossings;
  for (size_t k = begin + 1; k < samples; ++k) {
    const double a = trajectory[k - 1][best] - best_mean, b = trajectory[k][best] - best_mean;
    if (a < 0 && b >= 0) crossings.push_back((k - 1 + (-a) / (b - a)) * dt);
  }
  if (crossings.size() < 3)
    return MakeError("no period found: fewer than 3 oscillations of " +
                     std::to_string(seconds / 2) +
                     " s; record longer (--seconds) or export without --period");
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  return std::make_pair(period, crossings.front());
}

Result<KeyframeMotion> RecordKeyframes(const ControllerMaker& make,
                                       std::span<const std::string> servo_names,
                                       const RecordOptions& options) {
  if (!(options.hz > 0)) return MakeError("keyframe export: expected hz > 0");
  if (!(options.seconds > 0)) return MakeError("keyframe export: expected seconds > 0");
  const size_t num_servos = servo_names.size();
  KeyframeMotion motion;
  motion.origin = "export";
  motion.servos.assign(servo_names.begin(), servo_names.end());

  std::vector<double> times;
  double step = 1.0 / options.hz;
  bool loop = false;
  if (!options.period) {
    const auto n = static_cast<size_t>(std::floor(options.seconds * options.hz + kTimeSlack));
    for (size_t k = 0; k <= n; ++k) times.push_back(k / options.hz);
  } else {
    double period = 0, t0 = 0;
    if (options.period_seconds) {
      period = *options.period_seconds;
    } else {
      // Fine sampling: the controller's own update period, or 1 ms for continuous ones.
      auto probe = make();
      if (!probe.ok()) return probe.error();
      const double dt =
          (*probe)->update_period_seconds() > 0 ? (*probe)->update_period_seconds() : 0.001;
      auto estimate = EstimatePeriod(make, num_servos, options.seconds, dt);
      if (!estimate.ok()) return estimate.error();
      period = estimate->first;
      t0 = estimate->second;
    }
    if (!(period > 0) || !std::isfinite(period))
      return MakeError("keyframe export: the period must be > 0 seconds");
    const long n = std::max(2L, std::lround(period * options.hz));
    step = period / static_cast<double>(n);
    for (long i = 0; i < n; ++i) times.push_back(t0 + i * step);
    loop = true;
  }

  auto controller = make();
  if (!controller.ok()) return controller.error();
  std::vector<double> previous(num_servos, 0.0);
  for (size_t k = 0; k < times.size(); ++k) {
    auto targets = Sample(**controller, num_servos, times[k], previous);
    if (!targets.ok()) return targets.error();
    motion.keyframes.push_back(
        {KeyframeName(k), Quantized(std::move(targets).value(), options), 0});
  }
  for (size_t k = 0; k + 1 < times.size(); ++k)
    motion.transitions.push_back({static_cast<int>(k), static_cast<int>(k + 1), step, 0});
  if (loop) motion.transitions.push_back({static_cast<int>(times.size() - 1), 0, step, 0});
  motion.start = 0;
  return motion;
}

std::vector<int> DefaultMtnDirections(std::span<const std::string> servo_names) {
  std::vector<int> directions;
  for (const std::string& name : servo_names)
    directions.push_back(name.rfind("l_", 0) == 0 ? -1 : +1);
  return directions;
}

Result<MtnFile> FormatMtn(const KeyframeMotion& motion, std::span<const std::string> servo_names,
                          const MtnOptions& options) {
  if (servo_names.size() > kMtnIds - 1)
    return MakeError("mtn export: " + std::to_string(servo_names.size()) +
                     " servos do not fit IDs 1.." + std::to_string(kMtnIds - 1));
  const std::vector<int> directions =
      options.directions.empty() ? DefaultMtnDirections(servo_names) : options.directions;
  if (directions.size() != servo_names.size())
    return MakeError("mtn export: expected one direction per servo");

  // Map the motion's columns to IDs; servos it does not name stand at 0 rad like the player.
  std::vector<int> column_of(servo_names.size(), -1);
  for (size_t c = 0; c < motion.servos.size(); ++c) {
    auto it = std::find(servo_names.begin(), servo_names.end(), motion.servos[c]);
    if (it == servo_names.end())
      return MakeError("mtn export: servo '" + motion.servos[c] + "' is not in the robot");
    column_of[it - servo_names.begin()] = static_cast<int>(c);
  }

  MtnFile file;
  auto ticks_of = [&](double seconds_cumulative_from, double seconds_cumulative_to) {
    long ticks = std::lround(seconds_cumulative_to / kMtnTick) -
                 std::lround(seconds_cumulative_from / kMtnTick);
    if (ticks < kMtnMinTicks || ticks > kMtnMaxTicks) {
      ticks = std::clamp(ticks, kMtnMinTicks, kMtnMaxTicks);
      if (file.warnings.empty())
        file.warnings.push_back(
            "step times outside 0.072..2.04 s were clamped: the real robot plays those steps at a "
            "different speed than the simulator (use --hz 13 or lower for full fidelity)");
    }
    return ticks;
  };

  // Steps: an intro to the first keyframe, the lead-in, then the loop on pages of its own so the
  // last loop page can point back at the first.
  struct Step {
    int keyframe;
    long ticks;
  };
  std::vector<double> seconds_from(motion.keyframes.size(), 0.0);
  for (const auto& t : motion.transitions) seconds_from[t.from] = t.seconds;
  int cycle_start = -1;
  const std::vector<int> path = KeyframePath(motion, &cycle_start);
  std::vector<Step> lead, loop;
  lead.push_back({path[0], ticks_of(0, options.intro_seconds)});
  const size_t lead_end = cycle_start >= 0 ? static_cast<size_t>(cycle_start) : path.size() - 1;
  double t = 0;
  for (size_t i = 1; i <= lead_end; ++i) {
    const double next = t + seconds_from[path[i - 1]];
    lead.push_back({path[i], ticks_of(t, next)});
    t = next;
  }
  if (cycle_start >= 0) {
    t = 0;
    for (size_t i = cycle_start; i < path.size(); ++i) {
      const int to = i + 1 < path.size() ? path[i + 1] : path[cycle_start];
      const double next = t + seconds_from[path[i]];
      loop.push_back({to, ticks_of(t, next)});
      t = next;
    }
  }

  const int lead_pages = static_cast<int>((lead.size() + kMtnStepsPerPage - 1) / kMtnStepsPerPage);
  const int loop_pages = static_cast<int>((loop.size() + kMtnStepsPerPage - 1) / kMtnStepsPerPage);
  if (lead_pages + loop_pages > kMtnPages)
    return MakeError("mtn export: " + std::to_string(lead.size() + loop.size()) + " steps need " +
                     std::to_string(lead_pages + loop_pages) + " pages, more than the " +
                     std::to_string(kMtnPages) +
                     " a motion file holds; export fewer seconds or a lower --hz");
  file.pages_used = lead_pages + loop_pages;
  file.steps = static_cast<int>(lead.size() + loop.size());

  std::ostringstream out;
  out << "type=motion\nversion=1.00\nenable=0";
  for (int id = 1; id < kMtnIds; ++id) out << ' ' << (id <= static_cast<int>(servo_names.size()));
  out << '\n';

  auto write_step = [&](const Step& s) {
    out << "step=512";
    for (int id = 1; id < kMtnIds; ++id) {
      const size_t servo = static_cast<size_t>(id - 1);
      int units = kAx12Center;
      if (servo < servo_names.size() && column_of[servo] >= 0) {
        const double angle = motion.keyframes[s.keyframe].angles_rad[column_of[servo]];
        units = AngleToAx12Units(directions[servo] * angle);
      }
      out << ' ' << units;
    }
    char times[32];
    std::snprintf(times, sizeof times, " 0.000 %.3f\n", s.ticks * kMtnTick);
    out << times;
  };
  auto write_page = [&](const std::string& name, const Step* steps, size_t count, int next) {
    out << "page_begin\nname=" << name << "\ncompliance=";
    for (int id = 0; id < kMtnIds; ++id) out << (id ? " " : "") << kMtnCompliance;
    out << "\nplay_param=" << next << " 0 1 1.0 " << kMtnInertialForce << '\n';
    for (size_t i = 0; i < count; ++i) write_step(steps[i]);
    out << "page_end\n";
  };

  int page = 1;
  for (int p = 0; p < lead_pages; ++p, ++page) {
    const size_t first = static_cast<size_t>(p) * kMtnStepsPerPage;
    const size_t count = std::min<size_t>(kMtnStepsPerPage, lead.size() - first);
    const bool last = p + 1 == lead_pages;
    const int next = !last ? page + 1 : (loop_pages > 0 ? page + 1 : 0);
    write_page(p == 0 ? "simloid" : "", &lead[first], count, next);
  }
  const int loop_first_page = page;
  for (int p = 0; p < loop_pages; ++p, ++page) {
    const size_t first = static_cast<size_t>(p) * kMtnStepsPerPage;
    const size_t count = std::min<size_t>(kMtnStepsPerPage, loop.size() - first);
    const int next = p + 1 < loop_pages ? page + 1 : loop_first_page;
    write_page(p == 0 ? "simloid loop" : "", &loop[first], count, next);
  }
  for (; page <= kMtnPages; ++page) write_page("", nullptr, 0, 0);
  file.text = out.str();
  return file;
}

}  // namespace simloid
