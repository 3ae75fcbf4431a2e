#include "worker/gait/gait_tracker.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace simloid::gait {

namespace {

using C = GaitConstants;

double WrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }
double Degrees(double rad) { return rad * 180 / std::numbers::pi; }

int HeightBin(double z) {
  if (std::isnan(z)) return 0;  // a robot without feet: no height to bin
  const double i = std::floor((z - C::kHeightLowM) / C::kHeightBinM);
  return static_cast<int>(std::clamp(i, 0.0, static_cast<double>(C::kHeightBins - 1)));
}

// The lower median of a histogram, as its bin's centre (0 when empty).
double HistogramMedian(const std::array<uint32_t, C::kHeightBins>& h, uint64_t n) {
  if (n == 0) return 0;
  const uint64_t target = (n - 1) / 2;
  uint64_t seen = 0;
  for (int i = 0; i < C::kHeightBins; ++i) {
    seen += h[static_cast<size_t>(i)];
    if (seen > target) return C::kHeightLowM + (i + 0.5) * C::kHeightBinM;
  }
  return 0;
}

}  // namespace

GaitTracker::GaitTracker() = default;

void GaitTracker::AddStance(Foot& f, double z) {
  if (std::isnan(z)) return;
  ++f.stance_z[static_cast<size_t>(HeightBin(z))];
  f.deepest = f.stance_samples == 0 ? z : std::min(f.deepest, z);
  ++f.stance_samples;
}

void GaitTracker::Resolve(Foot& f, Foot& other, bool contact) {
  f.pending = false;
  f.air = !contact;
  if (contact) {
    // A flicker or a landing: the pending samples were stance.
    f.stance_travel += f.pending_travel;
    f.stance_yaw += f.pending_yaw;
    double_support_ += f.pending_double;
    // The seconds both feet were pending now hang on the other foot alone.
    other.pending_double += pending_both_;
  }
  // Otherwise a lift-off or a scuff: the pending samples were swing, and the seconds both
  // feet were pending had this foot in the air.
  f.pending_travel = f.pending_yaw = f.pending_double = 0;
  pending_both_ = 0;
}

bool GaitTracker::Update(Foot& f, const FootSample& s, double time, bool count) {
  Foot& other = &f == &left_ ? right_ : left_;
  const double travel = (s.sole_xy - f.last_xy).norm();
  const double turn = std::abs(WrapAngle(s.sole_yaw - f.last_yaw));
  const double previous_time = f.last_time;
  f.last_xy = s.sole_xy;
  f.last_yaw = s.sole_yaw;
  f.last_time = time;
  if (count) {
    f.total_travel += travel;
    if (!std::isnan(s.lowest_z)) {
      f.highest = f.any_count ? std::max(f.highest, s.lowest_z) : s.lowest_z;
      f.any_count = true;
    }
  }
  if (s.contact) AddStance(f, s.lowest_z);
  auto hold = [&] {  // a pending sample: booked when the foot's state is decided
    if (!count) return;
    f.pending_travel += travel;
    f.pending_yaw += turn;
  };
  if (s.contact) f.last_on_time = time;
  if (!f.air) {
    if (s.contact) {
      if (f.pending) Resolve(f, other, /*contact=*/true);
      // An interval between two samples is stance when the foot is in contact at both ends.
      if (count) {
        f.stance_travel += travel;
        f.stance_yaw += turn;
      }
      return false;
    }
    if (!f.pending) {
      f.pending = true;
      f.swing_peak_z = s.lowest_z;
    }
    f.swing_peak_z = std::max(f.swing_peak_z, s.lowest_z);
    hold();
    if (time - f.last_on_time >= C::kAirSeconds - C::kTimeEpsilon) Resolve(f, other, false);
    return false;
  }
  // In the air.
  f.swing_peak_z = std::max(f.swing_peak_z, s.lowest_z);
  if (!f.pending) {
    if (!s.contact) return false;
    // The first contact: its interval was swing; what follows is pending until it lasts.
    f.pending = true;
    f.land_from = previous_time;
  } else if (!s.contact) {
    hold();
    if (time - f.last_on_time >= C::kAirSeconds - C::kTimeEpsilon) {
      Resolve(f, other, false);
      if (count) ++f.scuffs;
    }
    return false;
  } else {
    hold();
  }
  if (time - f.land_from < C::kStanceSeconds - C::kTimeEpsilon) return false;
  Resolve(f, other, true);
  if (!count) return false;
  ++f.touchdowns;
  ++f.peak_z[static_cast<size_t>(HeightBin(f.swing_peak_z))];
  f.max_peak_z = f.touchdowns == 1 ? f.swing_peak_z : std::max(f.max_peak_z, f.swing_peak_z);
  return true;
}

void GaitTracker::Add(const GaitSample& s) {
  if (!started_) {
    started_ = true;
    first_ = s;
    last_time_ = s.time;
    controller_start_ = s.time;
    init_end_xy_ = s.midpoint_xy;
    last_pelvis_yaw_ = s.pelvis_yaw;
    for (auto [f, fs] : {std::pair{&left_, &s.left}, std::pair{&right_, &s.right}}) {
      f->last_xy = fs->sole_xy;
      f->last_yaw = fs->sole_yaw;
      f->last_on_time = f->last_time = s.time;
      if (fs->contact) AddStance(*f, fs->lowest_z);
    }
    return;
  }
  const double dt = s.time - last_time_;
  last_time_ = s.time;
  const bool count = s.controller_phase;
  if (!count) {
    controller_start_ = s.time;
    init_end_xy_ = s.midpoint_xy;
    init_yaw_ += WrapAngle(s.pelvis_yaw - last_pelvis_yaw_);
    last_pelvis_yaw_ = s.pelvis_yaw;
  }
  max_drop_ = std::max(max_drop_, first_.hip_height - s.hip_height);
  const double up_norm = s.up_axis.norm() * first_.up_axis.norm();
  if (up_norm > 0) max_tilt_cos_ = std::min(max_tilt_cos_, s.up_axis.dot(first_.up_axis) / up_norm);

  // Left first: two touchdowns in one sample count left, then right.
  for (int foot = 0; foot < 2; ++foot) {
    Foot& f = foot == 0 ? left_ : right_;
    if (Update(f, foot == 0 ? s.left : s.right, s.time, count)) {
      if (last_foot_ >= 0 && last_foot_ != foot) ++alternations_;
      last_foot_ = foot;
    }
  }
  if (!count) return;
  const bool l_sure = !left_.air && !left_.pending, r_sure = !right_.air && !right_.pending;
  if (l_sure && r_sure) {
    double_support_ += dt;
  } else if (l_sure && right_.pending) {
    right_.pending_double += dt;
  } else if (r_sure && left_.pending) {
    left_.pending_double += dt;
  } else if (left_.pending && right_.pending) {
    pending_both_ += dt;
  }
}

GaitFigures GaitTracker::Figures() const {
  GaitFigures g;
  g.controller_seconds = started_ ? last_time_ - controller_start_ : 0;
  for (auto [out, f] : {std::pair{&g.left, &left_}, std::pair{&g.right, &right_}}) {
    // A sample still pending at the end keeps the foot's state before it: a lift-off that
    // has not lasted is stance, a landing that has not lasted is swing.
    const bool held = f->pending && !f->air;
    const double stance_travel = f->stance_travel + (held ? f->pending_travel : 0);
    out->touchdowns = f->touchdowns;
    out->scuffs = f->scuffs;
    out->steps_per_second = g.controller_seconds > 0 ? f->touchdowns / g.controller_seconds : 0;
    out->stance_height_m = HistogramMedian(f->stance_z, f->stance_samples);
    out->deepest_m = f->deepest;
    if (f->touchdowns > 0) {
      out->median_clearance_m =
          std::max(0.0, HistogramMedian(f->peak_z, static_cast<uint64_t>(f->touchdowns)) -
                            out->stance_height_m);
      out->max_clearance_m = std::max(0.0, f->max_peak_z - out->stance_height_m);
    }
    if (f->any_count) out->max_lift_m = std::max(0.0, f->highest - out->stance_height_m);
    out->slip = f->total_travel >= C::kMinTravelM ? stance_travel / f->total_travel : 0;
    out->stance_yaw_deg = Degrees(f->stance_yaw + (held ? f->pending_yaw : 0));
  }
  g.touchdowns = left_.touchdowns + right_.touchdowns;
  g.alternation = g.touchdowns >= 2 ? static_cast<double>(alternations_) / (g.touchdowns - 1) : 0;
  double both = double_support_;
  const bool l_held = left_.pending && !left_.air, r_held = right_.pending && !right_.air;
  if (l_held) both += left_.pending_double;
  if (r_held) both += right_.pending_double;
  if (l_held && r_held) both += pending_both_;
  g.double_support = g.controller_seconds > 0 ? both / g.controller_seconds : 0;
  g.max_hip_drop_m = max_drop_;
  g.max_tilt_deg = Degrees(std::acos(std::clamp(max_tilt_cos_, -1.0, 1.0)));
  g.init_displacement_m = (init_end_xy_ - first_.midpoint_xy).norm();
  g.init_yaw_deg = Degrees(init_yaw_);
  return g;
}

namespace {

// Every figure, reduced over episodes one member at a time; counts are rounded back.
template <typename Reduce>
GaitFigures Combine(const std::vector<GaitFigures>& all, Reduce reduce) {
  GaitFigures out;
  if (all.empty()) return out;
  std::vector<double> v(all.size());
  auto over = [&](auto get) {
    for (size_t i = 0; i < all.size(); ++i) v[i] = get(all[i]);
    return reduce(v);
  };
  for (FootFigures GaitFigures::*foot : {&GaitFigures::left, &GaitFigures::right}) {
    for (double FootFigures::*m :
         {&FootFigures::steps_per_second, &FootFigures::median_clearance_m,
          &FootFigures::max_clearance_m, &FootFigures::max_lift_m, &FootFigures::stance_height_m,
          &FootFigures::slip, &FootFigures::stance_yaw_deg}) {
      out.*foot.*m = over([&](const GaitFigures& g) { return g.*foot.*m; });
    }
    for (int FootFigures::*m : {&FootFigures::touchdowns, &FootFigures::scuffs}) {
      out.*foot.*m = static_cast<int>(
          std::lround(over([&](const GaitFigures& g) { return static_cast<double>(g.*foot.*m); })));
    }
  }
  for (double GaitFigures::*m :
       {&GaitFigures::alternation, &GaitFigures::double_support, &GaitFigures::max_hip_drop_m,
        &GaitFigures::max_tilt_deg, &GaitFigures::init_displacement_m, &GaitFigures::init_yaw_deg,
        &GaitFigures::controller_seconds}) {
    out.*m = over([&](const GaitFigures& g) { return g.*m; });
  }
  out.touchdowns = static_cast<int>(
      std::lround(over([](const GaitFigures& g) { return static_cast<double>(g.touchdowns); })));
  return out;
}

}  // namespace

GaitFigures MeanGaitFigures(const std::vector<GaitFigures>& all) {
  return Combine(all, [](const std::vector<double>& v) {
    double sum = 0;  // in episode order: the same bits however the episodes ran
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  });
}

GaitFigures MedianGaitFigures(const std::vector<GaitFigures>& all) {
  return Combine(all, [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  });
}

}  // namespace simloid::gait
