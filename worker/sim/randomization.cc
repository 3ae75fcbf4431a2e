#include "worker/sim/randomization.h"

#include <algorithm>
#include <cmath>

#include "common/rng.h"
#include "common/seeds.h"

namespace simloid::sim {

namespace {

// Every quantity draws from a stream of its own (index = the field number), so adding a
// range to a setup never shifts the draws of the others.
Rng StreamFor(uint64_t episode_seed, int field) {
  return Rng(DeriveSeed(episode_seed, 0, static_cast<uint64_t>(field), kSeedPurposeWorld));
}

double Draw(Rng& s, const Interval& r) {
  return r.min() == r.max() ? r.min() : s.Uniform(r.min(), r.max());
}

std::vector<double> PerItem(uint64_t seed, int field, const Interval& r, int n) {
  Rng s = StreamFor(seed, field);
  std::vector<double> out(static_cast<size_t>(n));
  for (double& v : out) v = Draw(s, r);
  return out;
}

}  // namespace

WorldDraw DrawWorld(const Setup& setup, uint64_t episode_seed, int num_servos, int num_links) {
  WorldDraw d;
  d.setup = setup;
  d.noise.seed = DeriveSeed(episode_seed, 0, 0, kSeedPurposeSensorNoise);
  if (!setup.has_randomization()) return d;
  const Randomization& r = setup.randomization();
  Setup& s = d.setup;
  WorldVariation& v = d.variation;
  if (r.has_supply_voltage_v()) {
    Rng st = StreamFor(episode_seed, Randomization::kSupplyVoltageVFieldNumber);
    s.mutable_servo()->mutable_ax12()->set_supply_voltage_v(
        std::clamp(Draw(st, r.supply_voltage_v()), 7.0, 12.0));
  }
  if (r.has_stall_torque_scale())
    v.stall_scale = PerItem(episode_seed, Randomization::kStallTorqueScaleFieldNumber,
                            r.stall_torque_scale(), num_servos);
  if (r.has_no_load_speed_scale())
    v.speed_scale = PerItem(episode_seed, Randomization::kNoLoadSpeedScaleFieldNumber,
                            r.no_load_speed_scale(), num_servos);
  if (r.has_backlash_rad())
    v.backlash_rad =
        PerItem(episode_seed, Randomization::kBacklashRadFieldNumber, r.backlash_rad(), num_servos);
  auto rounded = [&](int field, const Interval& range) {
    std::vector<double> x = PerItem(episode_seed, field, range, num_servos);
    for (double& u : x) u = std::round(u);
    return x;
  };
  if (r.has_compliance_margin())
    v.compliance_margin =
        rounded(Randomization::kComplianceMarginFieldNumber, r.compliance_margin());
  if (r.has_compliance_slope())
    v.compliance_slope = rounded(Randomization::kComplianceSlopeFieldNumber, r.compliance_slope());
  if (r.has_floor_mu()) {
    Rng st = StreamFor(episode_seed, Randomization::kFloorMuFieldNumber);
    s.mutable_simulation()->mutable_floor()->set_mu(std::max(0.0, Draw(st, r.floor_mu())));
  }
  if (r.has_link_mass_scale())
    v.link_mass_scale = PerItem(episode_seed, Randomization::kLinkMassScaleFieldNumber,
                                r.link_mass_scale(), num_links);
  if (r.has_com_offset_m()) {
    std::vector<double> xyz = PerItem(episode_seed, Randomization::kComOffsetMFieldNumber,
                                      r.com_offset_m(), 3 * num_links);
    v.link_com_offset.resize(static_cast<size_t>(num_links));
    for (int l = 0; l < num_links; ++l)
      v.link_com_offset[l] = Eigen::Vector3d(xyz[3 * l], xyz[3 * l + 1], xyz[3 * l + 2]);
  }
  if (r.has_initial_pose_noise_rad()) {
    Rng st = StreamFor(episode_seed, Randomization::kInitialPoseNoiseRadFieldNumber);
    const double sigma = Draw(st, r.initial_pose_noise_rad());
    v.initial_pose_offset_rad.resize(static_cast<size_t>(num_servos));
    for (double& x : v.initial_pose_offset_rad) x = sigma * st.Normal();
  }
  if (r.has_accelerometer_noise()) {
    Rng st = StreamFor(episode_seed, Randomization::kAccelerometerNoiseFieldNumber);
    d.noise.accelerometer_sigma = std::max(0.0, Draw(st, r.accelerometer_noise()));
  }
  if (r.has_angle_noise_units()) {
    Rng st = StreamFor(episode_seed, Randomization::kAngleNoiseUnitsFieldNumber);
    d.noise.angle_sigma_units = std::max(0.0, Draw(st, r.angle_noise_units()));
  }
  if (r.has_latency_steps()) {
    Rng st = StreamFor(episode_seed, Randomization::kLatencyStepsFieldNumber);
    // max + 1 so the top of the range is drawn as often as the others once rounded down.
    const Interval& l = r.latency_steps();
    const double x = l.min() == l.max() ? l.min() : st.Uniform(l.min(), l.max() + 1);
    d.noise.latency_steps = std::max(0, static_cast<int>(std::floor(std::min(x, l.max()))));
  }
  if (r.has_sine_start_phase()) {
    Rng st = StreamFor(episode_seed, Randomization::kSineStartPhaseFieldNumber);
    // The loader keeps the range within [-1, 1], so a draw needs no clamp.
    s.mutable_controller()->mutable_sine()->set_start_phase(Draw(st, r.sine_start_phase()));
  }
  if (r.has_gyro_bias_rad_s()) {
    Rng st = StreamFor(episode_seed, Randomization::kGyroBiasRadSFieldNumber);
    d.noise.gyro_bias_rad_s = Draw(st, r.gyro_bias_rad_s());
  }
  if (r.has_gyro_noise_rad_s()) {
    Rng st = StreamFor(episode_seed, Randomization::kGyroNoiseRadSFieldNumber);
    d.noise.gyro_sigma_rad_s = std::max(0.0, Draw(st, r.gyro_noise_rad_s()));
  }
  Floor* floor = s.mutable_simulation()->mutable_floor();
  if (r.floor_types_size() > 0) {
    Rng st = StreamFor(episode_seed, Randomization::kFloorTypesFieldNumber);
    const uint64_t i = st.Next() % static_cast<uint64_t>(r.floor_types_size());
    floor->set_type(static_cast<Floor::Type>(r.floor_types(static_cast<int>(i))));
  }
  if (r.has_rough_max_height_m()) {
    Rng st = StreamFor(episode_seed, Randomization::kRoughMaxHeightMFieldNumber);
    floor->set_rough_max_height_m(std::max(0.0, Draw(st, r.rough_max_height_m())));
  }
  if (r.step_seconds_size() > 0) {
    Rng st = StreamFor(episode_seed, Randomization::kStepSecondsFieldNumber);
    const uint64_t i = st.Next() % static_cast<uint64_t>(r.step_seconds_size());
    s.mutable_simulation()->set_step_seconds(r.step_seconds(static_cast<int>(i)));
  }
  return d;
}

}  // namespace simloid::sim
