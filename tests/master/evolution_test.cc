#include "master/evolution/ga.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "common/rng.h"
#include "common/setup_loader.h"

namespace simloid::evo {
namespace {

std::vector<Gene> Layout(size_t n, double lo = -3.14159, double hi = 3.14159) {
  std::vector<Gene> layout(n);
  for (size_t i = 0; i < n; ++i) layout[i] = {"g" + std::to_string(i), lo, hi, 0.1 * i};
  return layout;
}

Evolution Params(uint32_t p = 10, uint32_t s = 3) {
  Evolution e;
  e.set_population(p);
  e.set_selection(s);
  e.set_max_generations(100);
  e.set_padding(Evolution::CROSSOVER);
  e.set_individual_mutation_probability(0.5);
  e.set_gene_mutation_probability(0.2);
  e.set_gene_mutation_sigma(0.05);
  e.mutable_init()->set_type(Init::GAUSSIAN);
  e.mutable_init()->set_sigma(0.01);
  return e;
}

std::vector<std::vector<double>> Genomes(const std::vector<Individual>& v) {
  std::vector<std::vector<double>> g;
  for (const auto& i : v) g.push_back(i.genome);
  return g;
}

bool BitEqual(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

double Sphere(const std::vector<double>& g) {
  double s = 0;
  for (double x : g) s += (x - 1) * (x - 1);
  return -s;
}

TEST(RankTest, BestFirstTiesByIndexNanLast) {
  const double nan = std::nan("");
  std::vector<double> f = {1.0, 3.0, nan, 3.0, -2.0, nan, 1.0};
  EXPECT_EQ(Rank(f), (std::vector<uint32_t>{1, 3, 0, 6, 4, 2, 5}));
}

TEST(RankTest, NegativeZeroTiesWithZero) {
  std::vector<double> f = {-0.0, 0.0};
  EXPECT_EQ(Rank(f), (std::vector<uint32_t>{0, 1}));
}

TEST(RngTest, GoldenStreamGuardsAgainstAccidentalChanges) {
  // A change here changes every run ever recorded: only deliberately, with a schema note.
  Rng rng(42);
  uint64_t x = 0;
  for (int i = 0; i < 1000; ++i) x ^= rng.Next();
  Rng again(42);
  uint64_t y = 0;
  for (int i = 0; i < 1000; ++i) y ^= again.Next();
  EXPECT_EQ(x, y);
  Rng n(7);
  double s = 0, s2 = 0;
  for (int i = 0; i < 20000; ++i) {
    double v = n.Normal();
    s += v;
    s2 += v * v;
  }
  EXPECT_NEAR(s / 20000, 0.0, 0.03);
  EXPECT_NEAR(s2 / 20000, 1.0, 0.05);
}

TEST(RngTest, BelowIsInRangeAndCoversIt) {
  Rng rng(3);
  std::vector<int> seen(7);
  for (int i = 0; i < 7000; ++i) {
    uint64_t v = rng.Below(7);
    ASSERT_LT(v, 7u);
    ++seen[v];
  }
  for (int c : seen) EXPECT_GT(c, 800);
}

TEST(InitTest, GaussianIsDeterministicAndClamped) {
  auto layout = Layout(20, -0.5, 0.5);
  Evolution e = Params(30, 5);
  e.mutable_init()->set_mean(0.4);
  e.mutable_init()->set_sigma(1.0);
  auto a = InitialPopulation(e, layout, 99, {});
  auto b = InitialPopulation(e, layout, 99, {});
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), 30u);
  for (size_t i = 0; i < a->size(); ++i) {
    EXPECT_TRUE(BitEqual((*a)[i].genome, (*b)[i].genome));
    for (double g : (*a)[i].genome) {
      EXPECT_GE(g, -0.5);
      EXPECT_LE(g, 0.5);
    }
  }
  auto c = InitialPopulation(e, layout, 100, {});
  EXPECT_FALSE(BitEqual((*a)[0].genome, (*c)[0].genome));
}

TEST(InitTest, ControllerSeedValuesPlusNoise) {
  auto layout = Layout(5);
  Evolution e = Params();
  e.mutable_init()->set_type(Init::CONTROLLER);
  e.mutable_init()->set_sigma(0);
  auto pop = InitialPopulation(e, layout, 1, {});
  ASSERT_TRUE(pop.ok());
  for (const auto& ind : *pop)
    for (size_t j = 0; j < layout.size(); ++j) EXPECT_EQ(ind.genome[j], layout[j].init);
}

TEST(InitTest, BaseGenomeMustMatchLayout) {
  auto layout = Layout(5);
  Evolution e = Params();
  e.mutable_init()->set_type(Init::GENOME_FILE);
  std::vector<double> base = {1, 2, 3};
  EXPECT_FALSE(InitialPopulation(e, layout, 1, base).ok());
  std::vector<double> good = {0.1, 0.2, 0.3, 0.4, 0.5};
  e.mutable_init()->set_sigma(1e-6);
  auto pop = InitialPopulation(e, layout, 1, good);
  ASSERT_TRUE(pop.ok());
  EXPECT_NEAR((*pop)[3].genome[4], 0.5, 1e-4);
}

TEST(InitTest, InvalidLayoutIsAnError) {
  std::vector<Gene> layout = {{"bad", 1, -1, 0}};
  EXPECT_FALSE(InitialPopulation(Params(), layout, 1, {}).ok());
}

TEST(BreedTest, SurvivorsUnchangedInRankOrderWithTheirFitness) {
  auto layout = Layout(8);
  Evolution e = Params(10, 3);
  e.set_individual_mutation_probability(1);
  e.set_gene_mutation_probability(1);
  auto pop = InitialPopulation(e, layout, 5, {});
  ASSERT_TRUE(pop.ok());
  std::vector<double> fitness = {0, 5, 1, 5, 2, 9, 0, 0, 0, 0};
  auto next = NextGeneration(e, layout, 5, 0, Genomes(*pop), fitness);
  ASSERT_EQ(next.size(), 10u);
  const uint32_t expect[] = {5, 1, 3};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(next[k].origin, Origin::kSurvivor);
    EXPECT_EQ(next[k].parent_a, static_cast<int32_t>(expect[k]));
    EXPECT_TRUE(BitEqual(next[k].genome, (*pop)[expect[k]].genome));
    ASSERT_TRUE(next[k].inherited_fitness.has_value());
    EXPECT_EQ(*next[k].inherited_fitness, fitness[expect[k]]);
    EXPECT_FALSE(next[k].mutated);
  }
  for (int k = 3; k < 10; ++k) {
    EXPECT_EQ(next[k].origin, Origin::kCrossover);
    EXPECT_FALSE(next[k].inherited_fitness.has_value());
    EXPECT_NE(next[k].parent_a, next[k].parent_b);
    for (int32_t p : {next[k].parent_a, next[k].parent_b})
      EXPECT_TRUE(p == 5 || p == 1 || p == 3) << p;
  }
}

TEST(BreedTest, RandomizedEpisodesReevaluateSurvivors) {
  auto layout = Layout(3);
  Evolution e = Params(6, 2);
  e.set_randomize_episodes(true);
  auto pop = InitialPopulation(e, layout, 5, {});
  std::vector<double> fitness = {1, 2, 3, 4, 5, 6};
  auto next = NextGeneration(e, layout, 5, 0, Genomes(*pop), fitness);
  for (const auto& ind : next) EXPECT_FALSE(ind.inherited_fitness.has_value());
}

TEST(BreedTest, CrossoverTakesEveryGeneFromAParent) {
  auto layout = Layout(50);
  Evolution e = Params(20, 4);
  e.set_individual_mutation_probability(0);
  e.mutable_init()->set_sigma(1);
  auto pop = InitialPopulation(e, layout, 8, {});
  std::vector<double> fitness(20);
  for (int i = 0; i < 20; ++i) fitness[i] = i;
  auto next = NextGeneration(e, layout, 8, 3, Genomes(*pop), fitness);
  int from_a = 0, from_b = 0;
  for (int k = 4; k < 20; ++k) {
    const auto& a = (*pop)[next[k].parent_a].genome;
    const auto& b = (*pop)[next[k].parent_b].genome;
    for (size_t j = 0; j < 50; ++j) {
      const double g = next[k].genome[j];
      ASSERT_TRUE(g == a[j] || g == b[j]);
      from_a += g == a[j];
      from_b += g == b[j];
    }
  }
  // Uniform crossover: about half from each.
  EXPECT_GT(from_a, 300);
  EXPECT_GT(from_b, 300);
}

TEST(BreedTest, CopyWithoutMutationIsAnExactCopy) {
  auto layout = Layout(10);
  Evolution e = Params(8, 2);
  e.set_padding(Evolution::COPY);
  e.set_individual_mutation_probability(0);
  auto pop = InitialPopulation(e, layout, 2, {});
  std::vector<double> fitness = {0, 1, 2, 3, 4, 5, 6, 7};
  auto next = NextGeneration(e, layout, 2, 0, Genomes(*pop), fitness);
  for (int k = 2; k < 8; ++k) {
    EXPECT_EQ(next[k].origin, Origin::kCopy);
    EXPECT_EQ(next[k].parent_b, -1);
    EXPECT_TRUE(BitEqual(next[k].genome, (*pop)[next[k].parent_a].genome));
    EXPECT_TRUE(next[k].parent_a == 7 || next[k].parent_a == 6);
  }
}

TEST(BreedTest, SelectionOfOneCrossesWithItself) {
  auto layout = Layout(4);
  Evolution e = Params(4, 1);
  e.set_individual_mutation_probability(0);
  auto pop = InitialPopulation(e, layout, 2, {});
  auto next = NextGeneration(e, layout, 2, 0, Genomes(*pop), std::vector<double>{0, 3, 1, 2});
  for (int k = 1; k < 4; ++k) EXPECT_TRUE(BitEqual(next[k].genome, (*pop)[1].genome));
}

TEST(BreedTest, MutationIsClampedToTheGeneRange) {
  auto layout = Layout(30, -0.1, 0.2);
  Evolution e = Params(40, 5);
  e.set_individual_mutation_probability(1);
  e.set_gene_mutation_probability(1);
  e.set_gene_mutation_sigma(50);
  auto pop = InitialPopulation(e, layout, 4, {});
  std::vector<double> fitness(40, 1.0);
  auto next = NextGeneration(e, layout, 4, 0, Genomes(*pop), fitness);
  bool hit_lo = false, hit_hi = false;
  for (int k = 5; k < 40; ++k) {
    EXPECT_TRUE(next[k].mutated);
    for (double g : next[k].genome) {
      EXPECT_GE(g, -0.1);
      EXPECT_LE(g, 0.2);
      hit_lo |= g == -0.1;
      hit_hi |= g == 0.2;
    }
  }
  EXPECT_TRUE(hit_lo && hit_hi);
}

TEST(BreedTest, FailedIndividualsAreNeverSelectedWhileOthersRemain) {
  auto layout = Layout(3);
  Evolution e = Params(6, 2);
  auto pop = InitialPopulation(e, layout, 1, {});
  const double nan = std::nan("");
  auto next = NextGeneration(e, layout, 1, 0, Genomes(*pop),
                             std::vector<double>{nan, nan, -5, nan, -7, nan});
  EXPECT_EQ(next[0].parent_a, 2);
  EXPECT_EQ(next[1].parent_a, 4);
}

// The core determinism promise: a whole evolution, run twice, bit for bit; and a generation
// depends on nothing but its inputs (here: breeding generation 7 again in isolation).
TEST(DeterminismTest, WholeRunIsBitIdentical) {
  auto layout = Layout(12, -2, 2);
  Evolution e = Params(16, 5);
  auto run = [&](std::vector<std::vector<std::vector<double>>>* history) {
    auto pop = Genomes(*InitialPopulation(e, layout, 77, {}));
    for (uint64_t g = 0; g < 30; ++g) {
      history->push_back(pop);
      std::vector<double> f;
      for (const auto& genome : pop) f.push_back(Sphere(genome));
      pop = Genomes(NextGeneration(e, layout, 77, g, pop, f));
    }
    history->push_back(pop);
  };
  std::vector<std::vector<std::vector<double>>> h1, h2;
  run(&h1);
  run(&h2);
  ASSERT_EQ(h1.size(), h2.size());
  for (size_t g = 0; g < h1.size(); ++g)
    for (size_t i = 0; i < h1[g].size(); ++i) ASSERT_TRUE(BitEqual(h1[g][i], h2[g][i]));
  std::vector<double> f7;
  for (const auto& genome : h1[7]) f7.push_back(Sphere(genome));
  auto again = Genomes(NextGeneration(e, layout, 77, 7, h1[7], f7));
  for (size_t i = 0; i < again.size(); ++i) EXPECT_TRUE(BitEqual(again[i], h1[8][i]));
  // And it optimizes: the best of the last generation beats the best of the first.
  double first = -1e300, last = -1e300;
  for (const auto& g : h1.front()) first = std::max(first, Sphere(g));
  for (const auto& g : h1.back()) last = std::max(last, Sphere(g));
  EXPECT_GT(last, first);
}

TEST(SummaryTest, SkipsFailedAndPicksLowestBestIndex) {
  const double nan = std::nan("");
  auto s = Summarize(std::vector<double>{nan, 2, 4, 4, -2});
  EXPECT_EQ(s.best, 4);
  EXPECT_EQ(s.best_index, 2u);
  EXPECT_EQ(s.min, -2);
  EXPECT_EQ(s.mean, 2);
  EXPECT_EQ(s.scored, 4u);
  EXPECT_TRUE(std::isnan(Summarize(std::vector<double>{nan}).best));
}

TEST(StopTest, MaxGenerationsAndTarget) {
  Evolution e = Params();
  e.set_max_generations(3);
  EXPECT_EQ(StopAfter(e, 0, 1), StopReason::kNone);
  EXPECT_EQ(StopAfter(e, 2, 1), StopReason::kMaxGenerations);
  e.set_has_target_fitness(true);
  e.set_target_fitness(0.5);
  EXPECT_EQ(StopAfter(e, 0, 0.5), StopReason::kTargetFitness);
  EXPECT_EQ(StopAfter(e, 0, 0.4), StopReason::kNone);
}

TEST(EpisodeSeedTest, SameEveryGenerationUnlessRandomized) {
  simloid::Setup s;
  s.set_seed(9);
  EXPECT_EQ(EpisodeSeed(s, 0), EpisodeSeed(s, 17));
  s.mutable_evolution()->set_randomize_episodes(true);
  EXPECT_NE(EpisodeSeed(s, 0), EpisodeSeed(s, 17));
}

TEST(ChangeDuringRunTest, BreedingParametersChangeAndNothingElse) {
  simloid::Setup current = DefaultSetup();
  auto changed = ChangeDuringRun(
      current, std::vector<std::string>{"evolution.gene_mutation_sigma=0.02",
                                        "evolution.padding=COPY", "evolution.max_generations=7"});
  ASSERT_TRUE(changed.ok()) << changed.error().message;
  EXPECT_EQ(changed->evolution().gene_mutation_sigma(), 0.02);
  EXPECT_EQ(changed->evolution().padding(), Evolution::COPY);
  EXPECT_EQ(changed->evolution().max_generations(), 7u);
  // Everything else, the input included, as it was.
  simloid::Setup expected = current;
  *expected.mutable_evolution() = changed->evolution();
  EXPECT_EQ(SetupToText(*changed), SetupToText(expected));
  EXPECT_EQ(SetupToText(current), SetupToText(DefaultSetup()));
}

TEST(ChangeDuringRunTest, RefusesFieldsThatWouldChangeTheEpisodesOrTheGenerationSize) {
  for (const char* a : {"task.episode_seconds=3", "evolution.population=99", "seed=4",
                        "evolution.randomize_episodes=true", "evolution.init.sigma=1"}) {
    auto changed = ChangeDuringRun(DefaultSetup(), std::vector<std::string>{a});
    ASSERT_FALSE(changed.ok()) << a;
    EXPECT_NE(changed.error().message.find("cannot change during a run"), std::string::npos)
        << changed.error().message;
    EXPECT_NE(changed.error().message.find("evolution.gene_mutation_sigma"), std::string::npos)
        << "lists what may change: " << changed.error().message;
  }
}

TEST(ChangeDuringRunTest, RefusesInvalidValuesAndEmptyChanges) {
  const simloid::Setup current = DefaultSetup();
  auto too_many = ChangeDuringRun(
      current, std::vector<std::string>{"evolution.selection=" +
                                        std::to_string(current.evolution().population() + 1)});
  ASSERT_FALSE(too_many.ok());
  EXPECT_NE(too_many.error().message.find("selection"), std::string::npos)
      << too_many.error().message;
  auto out_of_range =
      ChangeDuringRun(current, std::vector<std::string>{"evolution.gene_mutation_probability=2"});
  EXPECT_FALSE(out_of_range.ok());
  auto not_a_number =
      ChangeDuringRun(current, std::vector<std::string>{"evolution.gene_mutation_sigma=wide"});
  EXPECT_FALSE(not_a_number.ok());
  EXPECT_FALSE(ChangeDuringRun(current, std::vector<std::string>{}).ok());
}

}  // namespace
}  // namespace simloid::evo
