#pragma once
// The thesis's generational GA (§4.2.3, figure 4.4, appendix A), pure and deterministic: no I/O,
// no clocks, no global state. A generation is a function of (evolution parameters, gene layout,
// run seed, generation number, the previous generation's genomes and fitness values), and every
// random choice comes from a stream DeriveSeed(seed, generation, index, purpose) of its own, so
// the result does not depend on how many workers evaluated the parents, in which order, or how
// often the master restarted in between.
//
// Breeding generation g+1 from generation g (P = population, S = selection):
//   1. Rank g by fitness, best first; ties by the lower index; failed (NaN) individuals last.
//   2. Indices 0..S-1 of g+1 are the S best, unchanged, in rank order ("survivors").
//   3. Each index k in S..P-1 draws, from stream (seed, g+1, k, kSeedPurposeBreed):
//        parent a uniformly among the S survivors;
//        CROSSOVER: parent b uniformly among the other S-1 survivors (a itself when S = 1), then
//                   uniform crossover: every gene from a or b with probability 1/2;
//        COPY:      the genome of a;
//      then, with the per-individual mutation probability, every gene with the per-gene
//      probability gets N(0, sigma) added; the result is clamped to the gene's [min, max].
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/gene.h"
#include "common/status.h"
#include "proto/setup.pb.h"

namespace simloid::evo {

// The genes the GA evolves are the controllers' own (common/gene.h); evo::Gene names the same
// struct for the GA's callers.
using simloid::Gene;

// kSample: drawn from a search distribution (CMA-ES), no parents.
enum class Origin { kInit, kSurvivor, kCrossover, kCopy, kSample };
const char* OriginName(Origin origin);

struct Individual {
  std::vector<double> genome;
  Origin origin = Origin::kInit;
  // Indices in the previous generation; -1 when there is none.
  int32_t parent_a = -1;
  int32_t parent_b = -1;
  bool mutated = false;
  // Set for survivors when episodes are not randomized: their fitness is still valid (same
  // genome, same episode seed), so they are not evaluated again.
  std::optional<double> inherited_fitness;
};

// Best first; equal fitness by the lower index; NaN (failed) after every number, by index.
std::vector<uint32_t> Rank(std::span<const double> fitness);

// Generation 0. GAUSSIAN: every gene ~ N(mean, sigma); CONTROLLER: Gene.init + N(0, sigma);
// GENOME_FILE / RUN_BEST: base[i] + N(0, sigma); always clamped to the gene range. Individual i
// draws from stream (seed, 0, i, kSeedPurposeInit).
// REQUIRES: base.size() == layout.size() for GENOME_FILE and RUN_BEST (else an Error).
Result<std::vector<Individual>> InitialPopulation(const Evolution& evolution,
                                                  std::span<const Gene> layout, uint64_t seed,
                                                  std::span<const double> base);

// Generation `generation + 1` from generation `generation` (see the file comment).
// REQUIRES: genomes.size() == fitness.size() == population, 1 <= selection <= population,
// every genome of layout.size() genes.
std::vector<Individual> NextGeneration(const Evolution& evolution, std::span<const Gene> layout,
                                       uint64_t seed, uint64_t generation,
                                       std::span<const std::vector<double>> genomes,
                                       std::span<const double> fitness);

// simloid::EpisodeSeed (common/seeds.h) for this setup's seed and randomize_episodes.
uint64_t EpisodeSeed(const Setup& setup, uint64_t generation);

struct GenerationStats {
  double best = 0;  // NaN when nothing was evaluated successfully
  double mean = 0;  // over individuals with a number, in index order
  double min = 0;
  uint32_t best_index = 0;  // lowest index among the best
  uint32_t scored = 0;      // individuals with a number (not failed)
};
GenerationStats Summarize(std::span<const double> fitness);

enum class StopReason { kNone, kMaxGenerations, kTargetFitness };
const char* StopReasonName(StopReason reason);
// Whether the run ends once generation `generation` (0-based) is complete with this best.
StopReason StopAfter(const Evolution& evolution, uint64_t generation, double best);

// The setup fields a running evolution may change (thesis §3.4.4: the evolution module "is even
// configurable while during a running evolution"): the breeding and stopping parameters, which
// act from the next generation on. Not the population (it sizes a generation), the init (used
// once), randomize_episodes (it decides the episode seeds) or anything outside `evolution`: a
// changed episode would make one run's fitness values incomparable.
const std::vector<std::string>& ChangeableDuringRun();

// Applies "field.path=value" assignments to a copy of a running run's setup `current`; an
// Error, leaving nothing changed, when a field may not change during a run, is unknown, or makes
// the setup invalid.
Result<Setup> ChangeDuringRun(const Setup& current, std::span<const std::string> assignments);

// Rejects layouts the GA cannot work with (min > max, NaN bounds).
Status ValidateLayout(std::span<const Gene> layout);

}  // namespace simloid::evo
