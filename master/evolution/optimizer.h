#pragma once
// The ask–tell seam between the broker and an evolutionary algorithm (pycma's and Nevergrad's
// ask/tell shape). An optimizer is pure: no I/O, no clocks; Ask(g) is a function of its state,
// the run seed and g, and every random draw comes from a stream DeriveSeed(seed, g, index,
// purpose) of common/rng.h, never from std:: distributions.
//
// The broker's cycle, per generation g (higher fitness is better, NaN = failed):
//   Ask(g) -> genomes; SaveState() is stored with g in the transaction that inserts them;
//   ... workers evaluate ...
//   Tell(g, genomes, fitness); Stop() or Ask(g + 1).
// After a crash the broker makes a fresh optimizer, LoadState()s what was stored with the
// current generation and goes on with Tell: the same bits as a run that never stopped.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/status.h"
#include "master/evolution/ga.h"
#include "proto/setup.pb.h"

namespace simloid::evo {

struct OptimizerInfo {
  std::string algorithm;        // "GA", "CMA_ES"
  std::optional<double> sigma;  // the step size (CMA-ES, normalized units); none for the GA
  uint32_t restarts = 0;
  std::string restart_reason;  // the stopping criterion behind the last restart
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;

  // The individuals of `generation`. REQUIRES: generation 0 first, then generation g + 1 only
  // after Tell(g).
  virtual Result<std::vector<Individual>> Ask(uint64_t generation) = 0;

  // The outcome of the generation last asked. REQUIRES: genomes are those Ask returned,
  // fitness.size() == genomes.size().
  virtual void Tell(uint64_t generation, std::span<const std::vector<double>> genomes,
                    std::span<const double> fitness) = 0;

  // After Tell: why this optimizer has nothing left to try ("tolx", "max_evaluations"...), or
  // empty. The setup's max_generations and target_fitness are the broker's (StopAfter).
  virtual std::string Stop() const { return ""; }

  // Everything Tell needs after Ask, as bytes (proto/optimizer_state.proto); empty when
  // nothing is needed (the GA: Tell brings the whole generation).
  virtual std::string SaveState() const = 0;
  // REQUIRES: a fresh optimizer of the same setup. An Error when the bytes are not a state of
  // this optimizer and layout.
  virtual Status LoadState(const std::string& bytes) = 0;

  virtual OptimizerInfo Info() const = 0;
};

// The optimizer for setup.evolution.algorithm. `base` is the starting genome for GENOME_FILE
// and RUN_BEST inits (lifted to the layout), empty otherwise.
Result<std::unique_ptr<Optimizer>> MakeOptimizer(const Setup& setup, std::span<const Gene> layout,
                                                 std::span<const double> base);

// evolution.algorithm as printed in status ("GA", "CMA_ES").
const char* AlgorithmName(const Evolution& evolution);

// ChangeableDuringRun (ga.h) for the setup's algorithm: CMA-ES may change only its stopping
// fields; everything else shapes its state.
const std::vector<std::string>& ChangeableDuringRun(const Setup& setup);

}  // namespace simloid::evo
