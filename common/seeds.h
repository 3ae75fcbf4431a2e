#pragma once
// Every random choice derives from the run's seed through these functions, so a run is a pure
// function of (setup, seed, fitness values) however its work is spread or interrupted.
#include <cstdint>

namespace simloid {

// SplitMix64 finalizer: a bijective 64-bit mix with good avalanche.
constexpr uint64_t MixSeed(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Seed for stream `purpose` (see kSeedPurpose*) of (run seed, generation, index).
constexpr uint64_t DeriveSeed(uint64_t run_seed, uint64_t generation, uint64_t index,
                              uint64_t purpose) {
  return MixSeed(MixSeed(MixSeed(MixSeed(run_seed) ^ generation) ^ index) ^ purpose);
}

inline constexpr uint64_t kSeedPurposeInit = 1;     // initial population
inline constexpr uint64_t kSeedPurposeBreed = 2;    // selection, crossover, mutation
inline constexpr uint64_t kSeedPurposeEpisode = 3;  // episode seed handed to the worker
inline constexpr uint64_t kSeedPurposeSample = 4;   // CMA-ES: an offspring's N(0, I) draw
inline constexpr uint64_t kSeedPurposeRestart = 5;  // CMA-ES: a restart's mean and size
// Rough floor obstacles (worker/sim) when rough_seed is 0: drawn from the episode seed, so each
// episode seed meets its own floor.
inline constexpr uint64_t kSeedPurposeRoughFloor = 6;
inline constexpr uint64_t kSeedPurposeWorld = 7;  // a randomized world's draws (index = field)
inline constexpr uint64_t kSeedPurposeSensorNoise = 8;  // a randomized world's readout noise
inline constexpr uint64_t kSeedPurposeEvaluation =
    9;  // episode k >= 1 of a genome's K (setup.evaluation)
// `evo-worker robustness` trials: a purpose evolution never uses, so its worlds never occur in
// a run (DeriveSeed mixes the purpose in last).
inline constexpr uint64_t kSeedPurposeRobustness = 10;

// The episode seed of every individual of `generation`. The index is deliberately not part of
// it: all individuals of a generation meet the same episode, so truncation selection compares
// like with like. Without randomized episodes every generation uses generation 0's seed, so a
// survivor's stored fitness stays valid, and `evo-worker eval` replays any of its genomes.
constexpr uint64_t EpisodeSeed(uint64_t run_seed, bool randomize_episodes, uint64_t generation) {
  return DeriveSeed(run_seed, randomize_episodes ? generation : 0, 0, kSeedPurposeEpisode);
}

}  // namespace simloid
