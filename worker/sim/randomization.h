#pragma once
// Randomized worlds (issue 7): one episode's draw from setup.randomization, a pure function of
// (setup, episode seed). What changes the setup (floor, step, supply voltage) comes back as an
// effective setup; what differs per servo or per link as a WorldVariation for World::Create;
// what the controller reads (noise, latency) as SensorNoise for the episode runner.
#include <cstdint>

#include "proto/setup.pb.h"
#include "worker/sim/world.h"

namespace simloid::sim {

struct SensorNoise {
  double accelerometer_sigma = 0;  // readout units (1.0 = 11.72 m/s^2)
  double angle_sigma_units = 0;    // AX-12 position units
  int latency_steps = 0;
  double gyro_bias_rad_s = 0;
  double gyro_sigma_rad_s = 0;  // per physics step
  uint64_t seed = 0;            // the noise stream of this episode
};

struct WorldDraw {
  Setup setup;  // the setup with this episode's world-wide draws applied
  WorldVariation variation;
  SensorNoise noise;
};

// `num_servos` and `num_links` size the per-servo and per-link draws (the robot model's).
WorldDraw DrawWorld(const Setup& setup, uint64_t episode_seed, int num_servos, int num_links);

}  // namespace simloid::sim
