#include "master/evolution/ga.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

#include "common/rng.h"
#include "common/seeds.h"
#include "common/setup_loader.h"
#include "master/evolution/optimizer.h"

namespace simloid::evo {
namespace {

double Clamp(double v, const Gene& spec) { return std::clamp(v, spec.min, spec.max); }

// NaN (a failed individual) must rank after every number, and the order must be total so that
// std::sort is well defined and the ranking is the same on every platform.
bool RanksBefore(std::span<const double> fitness, uint32_t a, uint32_t b) {
  const double fa = fitness[a], fb = fitness[b];
  const bool na = std::isnan(fa), nb = std::isnan(fb);
  if (na != nb) return nb;
  if (!na && fa != fb) return fa > fb;
  return a < b;
}

}  // namespace

const char* OriginName(Origin origin) {
  switch (origin) {
    case Origin::kInit: return "init";
    case Origin::kSurvivor: return "survivor";
    case Origin::kCrossover: return "crossover";
    case Origin::kCopy: return "copy";
    case Origin::kSample: return "sample";
  }
  return "?";
}

std::vector<uint32_t> Rank(std::span<const double> fitness) {
  std::vector<uint32_t> order(fitness.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return RanksBefore(fitness, a, b); });
  return order;
}

Status ValidateLayout(std::span<const Gene> layout) {
  for (size_t i = 0; i < layout.size(); ++i) {
    const Gene& g = layout[i];
    if (std::isnan(g.min) || std::isnan(g.max) || g.min > g.max) {
      return MakeError("gene " + std::to_string(i) + " (" + g.name + "): invalid range [" +
                       std::to_string(g.min) + ", " + std::to_string(g.max) + "]");
    }
  }
  return Status::Ok();
}

Result<std::vector<Individual>> InitialPopulation(const Evolution& evolution,
                                                  std::span<const Gene> layout, uint64_t seed,
                                                  std::span<const double> base) {
  if (Status s = ValidateLayout(layout); !s.ok()) return s.error();
  const Init& init = evolution.init();
  const bool from_base = init.type() == Init::GENOME_FILE || init.type() == Init::RUN_BEST;
  if (from_base && base.size() != layout.size()) {
    return MakeError("evolution.init: the starting genome has " + std::to_string(base.size()) +
                     " genes, the controller expects " + std::to_string(layout.size()));
  }
  std::vector<Individual> population(evolution.population());
  for (uint32_t i = 0; i < population.size(); ++i) {
    Rng rng(DeriveSeed(seed, 0, i, kSeedPurposeInit));
    std::vector<double>& genome = population[i].genome;
    genome.resize(layout.size());
    for (size_t j = 0; j < layout.size(); ++j) {
      double center;
      switch (init.type()) {
        case Init::CONTROLLER: center = layout[j].init; break;
        case Init::GENOME_FILE:
        case Init::RUN_BEST: center = base[j]; break;
        default: center = init.mean(); break;  // GAUSSIAN, and the unset default
      }
      genome[j] = Clamp(center + init.sigma() * rng.Normal(), layout[j]);
    }
  }
  return population;
}

std::vector<Individual> NextGeneration(const Evolution& evolution, std::span<const Gene> layout,
                                       uint64_t seed, uint64_t generation,
                                       std::span<const std::vector<double>> genomes,
                                       std::span<const double> fitness) {
  const uint32_t population = evolution.population();
  const uint32_t selection = evolution.selection();
  assert(genomes.size() == population && fitness.size() == population);
  assert(selection >= 1 && selection <= population);
  const std::vector<uint32_t> ranked = Rank(fitness);
  const uint64_t next = generation + 1;
  const bool copy = evolution.padding() == Evolution::COPY;

  std::vector<Individual> out(population);
  // Survivors: unchanged, in rank order.
  for (uint32_t k = 0; k < selection; ++k) {
    Individual& child = out[k];
    child.genome = genomes[ranked[k]];
    child.origin = Origin::kSurvivor;
    child.parent_a = static_cast<int32_t>(ranked[k]);
    if (!evolution.randomize_episodes()) child.inherited_fitness = fitness[ranked[k]];
  }
  // Padding: crossover or copy, then mutation; each child from its own stream.
  for (uint32_t k = selection; k < population; ++k) {
    Rng rng(DeriveSeed(seed, next, k, kSeedPurposeBreed));
    Individual& child = out[k];
    const uint32_t ia = static_cast<uint32_t>(rng.Below(selection));
    const std::vector<double>& a = genomes[ranked[ia]];
    child.parent_a = static_cast<int32_t>(ranked[ia]);
    if (copy) {
      child.origin = Origin::kCopy;
      child.genome = a;
    } else {
      child.origin = Origin::kCrossover;
      uint32_t ib = ia;
      if (selection > 1) {
        ib = static_cast<uint32_t>(rng.Below(selection - 1));
        if (ib >= ia) ++ib;
      }
      const std::vector<double>& b = genomes[ranked[ib]];
      child.parent_b = static_cast<int32_t>(ranked[ib]);
      child.genome.resize(a.size());
      for (size_t j = 0; j < a.size(); ++j) child.genome[j] = rng.Chance(0.5) ? a[j] : b[j];
    }
    if (rng.Chance(evolution.individual_mutation_probability())) {
      for (size_t j = 0; j < child.genome.size(); ++j) {
        if (!rng.Chance(evolution.gene_mutation_probability())) continue;
        child.genome[j] =
            Clamp(child.genome[j] + evolution.gene_mutation_sigma() * rng.Normal(), layout[j]);
        child.mutated = true;
      }
    }
  }
  return out;
}

uint64_t EpisodeSeed(const Setup& setup, uint64_t generation) {
  return simloid::EpisodeSeed(setup.seed(), setup.evolution().randomize_episodes(), generation);
}

GenerationStats Summarize(std::span<const double> fitness) {
  GenerationStats s;
  s.best = std::nan("");
  s.min = std::nan("");
  double sum = 0;
  for (uint32_t i = 0; i < fitness.size(); ++i) {
    const double f = fitness[i];
    if (std::isnan(f)) continue;
    if (s.scored == 0 || f > s.best) {
      s.best = f;
      s.best_index = i;
    }
    if (s.scored == 0 || f < s.min) s.min = f;
    sum += f;
    ++s.scored;
  }
  s.mean = s.scored ? sum / s.scored : std::nan("");
  return s;
}

const char* StopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::kNone: return "";
    case StopReason::kMaxGenerations: return "max_generations";
    case StopReason::kTargetFitness: return "target_fitness";
  }
  return "?";
}

StopReason StopAfter(const Evolution& evolution, uint64_t generation, double best) {
  if (evolution.has_target_fitness() && !std::isnan(best) && best >= evolution.target_fitness())
    return StopReason::kTargetFitness;
  if (generation + 1 >= evolution.max_generations()) return StopReason::kMaxGenerations;
  return StopReason::kNone;
}

const std::vector<std::string>& ChangeableDuringRun() {
  static const std::vector<std::string> fields = {
      "evolution.selection",
      "evolution.max_generations",
      "evolution.padding",
      "evolution.individual_mutation_probability",
      "evolution.gene_mutation_probability",
      "evolution.gene_mutation_sigma",
      "evolution.has_target_fitness",
      "evolution.target_fitness",
  };
  return fields;
}

Result<Setup> ChangeDuringRun(const Setup& current, std::span<const std::string> assignments) {
  if (assignments.empty()) return MakeError("expected at least one field.path=value");
  const std::vector<std::string>& allowed = ChangeableDuringRun(current);
  Setup changed = current;
  for (const std::string& a : assignments) {
    const std::string path = a.substr(0, a.find('='));
    if (std::find(allowed.begin(), allowed.end(), path) == allowed.end()) {
      std::string list;
      for (const std::string& f : allowed) list += (list.empty() ? "" : ", ") + f;
      return MakeError("'" + a + "': " + path +
                       " cannot change during a run (start a new run from this one's best "
                       "instead); changeable: " +
                       list);
    }
    if (Status s = ApplyOverride(changed, a); !s.ok()) return s.error();
  }
  if (Status s = ValidateSetup(changed, "changed setup"); !s.ok()) return s.error();
  return changed;
}

}  // namespace simloid::evo
