#include "master/evolution/cma_es.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>

#include "common/setup_loader.h"
#include "master/evolution/optimizer.h"

namespace simloid::evo {
namespace {

// Reference figures: evaluations of pycma's purecma.py (the CMA-ES authors' reference
// implementation, CMA-ES/pycma commit 8d16505; how: tests/master/purecma_reference.py) to
// reach f <= 1e-8 in 10-D, mean over seeds 0..9, from the same start and step size as below:
//   sphere x0 = 1, sigma 0.5: 1,435; ellipsoid (condition 1e6) x0 = 1, sigma 0.5: 5,815;
//   Rosenbrock x0 = 0, sigma 0.5: 6,440.
// Our runs average over 10 seeds too, so one lucky seed cannot pass the +-25 % band.
constexpr double kSphereReference = 1435;
constexpr double kEllipsoidReference = 5815;
constexpr double kRosenbrockReference = 6440;

using Function = std::function<double(const std::vector<double>&)>;

double Sphere(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v * v;
  return s;
}
double Ellipsoid(const std::vector<double>& x) {
  double s = 0;
  const double n = static_cast<double>(x.size());
  for (size_t i = 0; i < x.size(); ++i) s += std::pow(10.0, 6.0 * i / (n - 1)) * x[i] * x[i];
  return s;
}
double Rosenbrock(const std::vector<double>& x) {
  double s = 0;
  for (size_t i = 0; i + 1 < x.size(); ++i)
    s += 100 * std::pow(x[i] * x[i] - x[i + 1], 2) + std::pow(x[i] - 1, 2);
  return s;
}
double Rastrigin(const std::vector<double>& x) {
  double s = 10.0 * static_cast<double>(x.size());
  for (double v : x) s += v * v - 10 * std::cos(2 * std::numbers::pi * v);
  return s;
}

std::vector<Gene> Layout(size_t n, double lo, double hi, double init) {
  std::vector<Gene> layout(n);
  for (size_t i = 0; i < n; ++i) layout[i] = {"g" + std::to_string(i), lo, hi, init};
  return layout;
}

// A CMA-ES setup over genes in [-5, 5] starting from every gene = x0 (CONTROLLER init);
// `sigma` absolute, so sigma0 = sigma / 10.
Setup CmaSetup(uint64_t seed, double sigma) {
  simloid::Setup s = DefaultSetup();
  s.set_seed(seed);
  Evolution* e = s.mutable_evolution();
  e->set_algorithm(Evolution::CMA_ES);
  e->mutable_init()->set_type(Init::CONTROLLER);
  e->mutable_cma_es()->set_sigma0(sigma / 10);
  return s;
}

struct Outcome {
  uint64_t evaluations = 0;
  double best = INFINITY;
  std::string stop;
  uint32_t restarts = 0;
};

// Minimizes f (fitness = -f) until f <= target, the optimizer stops, or `cap` evaluations.
Outcome Minimize(const Setup& setup, const Function& f, size_t n, double x0, double target,
                 uint64_t cap) {
  const std::vector<Gene> layout = Layout(n, -5, 5, x0);
  auto opt = MakeOptimizer(setup, layout, {});
  EXPECT_TRUE(opt.ok());
  Outcome out;
  for (uint64_t g = 0; out.evaluations < cap; ++g) {
    auto gen = (*opt)->Ask(g);
    EXPECT_TRUE(gen.ok()) << gen.error().message;
    std::vector<std::vector<double>> genomes;
    std::vector<double> fitness;
    for (const Individual& i : *gen) {
      genomes.push_back(i.genome);
      const double v = f(i.genome);
      fitness.push_back(-v);
      out.best = std::min(out.best, v);
      ++out.evaluations;
      if (out.best <= target) break;
    }
    if (out.best <= target) break;
    (*opt)->Tell(g, genomes, fitness);
    out.restarts = (*opt)->Info().restarts;
    out.stop = (*opt)->Stop();
    if (!out.stop.empty()) break;
  }
  return out;
}

double MeanEvaluations(const Function& f, double x0, double sigma, int seeds) {
  double sum = 0;
  for (int s = 0; s < seeds; ++s) {
    Outcome o = Minimize(CmaSetup(100 + s, sigma), f, 10, x0, 1e-8, 100000);
    EXPECT_LE(o.best, 1e-8) << "seed " << s << " stopped by " << o.stop;
    sum += static_cast<double>(o.evaluations);
  }
  std::printf("mean evaluations to 1e-8 over %d seeds: %.0f\n", seeds, sum / seeds);
  return sum / seeds;
}

TEST(CmaEsTest, DefaultLambdaAndWeights) {
  EXPECT_EQ(CmaEsOptimizer::DefaultLambda(10), 10u);  // 4 + floor(3 ln 10) = 4 + 6
  EXPECT_EQ(CmaEsOptimizer::DefaultLambda(2), 6u);
  EXPECT_EQ(CmaEsOptimizer::DefaultLambda(100), 17u);
  auto opt = MakeOptimizer(CmaSetup(1, 1), Layout(10, -5, 5, 0), {});
  ASSERT_TRUE(opt.ok());
  auto gen = (*opt)->Ask(0);
  ASSERT_TRUE(gen.ok());
  EXPECT_EQ(gen->size(), 10u);
  EXPECT_EQ((*opt)->Info().algorithm, "CMA_ES");
  EXPECT_DOUBLE_EQ(*(*opt)->Info().sigma, 0.1);
}

TEST(CmaEsTest, SphereWithinReference) {
  const double mean = MeanEvaluations(Sphere, 1, 0.5, 10);
  EXPECT_NEAR(mean, kSphereReference, 0.25 * kSphereReference);
}

TEST(CmaEsTest, EllipsoidWithinReference) {
  const double mean = MeanEvaluations(Ellipsoid, 1, 0.5, 10);
  EXPECT_NEAR(mean, kEllipsoidReference, 0.25 * kEllipsoidReference);
}

TEST(CmaEsTest, RosenbrockWithinReference) {
  const double mean = MeanEvaluations(Rosenbrock, 0, 0.5, 10);
  EXPECT_NEAR(mean, kRosenbrockReference, 0.25 * kRosenbrockReference);
}

TEST(CmaEsTest, IpopSolvesRastrigin) {
  // [IPOP]: restarts with doubling lambda find the global optimum of the 10-D Rastrigin
  // function, which a single default run almost never does.
  for (uint64_t seed : {1, 2, 3}) {
    simloid::Setup s = CmaSetup(seed, 2);
    s.mutable_evolution()->mutable_cma_es()->set_restarts(CmaEs::IPOP);
    s.mutable_evolution()->mutable_cma_es()->set_restart_mean(CmaEs::UNIFORM);
    Outcome o = Minimize(s, Rastrigin, 10, 3, 1e-8, 2000000);
    std::printf("IPOP seed %llu: %u restarts, %llu evaluations\n",
                static_cast<unsigned long long>(seed), o.restarts,
                static_cast<unsigned long long>(o.evaluations));
    EXPECT_LE(o.best, 1e-8) << "seed " << seed << ": " << o.restarts << " restarts, "
                            << o.evaluations << " evaluations, stop " << o.stop;
    EXPECT_GT(o.restarts, 0u);
  }
}

TEST(CmaEsTest, BipopSolvesRastrigin) {
  // [BIPOP] spends about half its restarts on small populations: it gets more of them.
  simloid::Setup s = CmaSetup(4, 2);
  s.mutable_evolution()->mutable_cma_es()->set_restarts(CmaEs::BIPOP);
  s.mutable_evolution()->mutable_cma_es()->set_max_restarts(30);
  s.mutable_evolution()->mutable_cma_es()->set_restart_mean(CmaEs::UNIFORM);
  Outcome o = Minimize(s, Rastrigin, 10, 3, 1e-8, 2000000);
  std::printf("BIPOP: %u restarts, %llu evaluations\n", o.restarts,
              static_cast<unsigned long long>(o.evaluations));
  EXPECT_LE(o.best, 1e-8) << o.restarts << " restarts, stop " << o.stop;
}

TEST(CmaEsTest, SeparableSolvesEllipsoid) {
  simloid::Setup s = CmaSetup(5, 0.5);
  s.mutable_evolution()->mutable_cma_es()->set_separable(true);
  Outcome o = Minimize(s, Ellipsoid, 10, 1, 1e-8, 100000);
  EXPECT_LE(o.best, 1e-8) << o.stop;
  // [SEP]: on a separable function the diagonal model learns faster than the full one.
  Outcome full = Minimize(CmaSetup(5, 0.5), Ellipsoid, 10, 1, 1e-8, 100000);
  EXPECT_LT(o.evaluations, full.evaluations);
}

TEST(CmaEsTest, MirroredSolvesSphere) {
  simloid::Setup s = CmaSetup(6, 0.5);
  s.mutable_evolution()->mutable_cma_es()->set_mirrored(true);
  const std::vector<Gene> layout = Layout(4, -5, 5, 1);
  auto opt = MakeOptimizer(s, layout, {});
  ASSERT_TRUE(opt.ok());
  auto gen = (*opt)->Ask(0);
  ASSERT_TRUE(gen.ok());
  // Sample 1 is sample 0 mirrored through the mean (u = 0.6): genes sum to 2 * 1.
  for (size_t j = 0; j < 4; ++j) EXPECT_NEAR((*gen)[0].genome[j] + (*gen)[1].genome[j], 2.0, 1e-12);
  Outcome o = Minimize(s, Sphere, 10, 1, 1e-8, 100000);
  EXPECT_LE(o.best, 1e-8) << o.stop;
}

TEST(CmaEsTest, GenomesStayInRangeAndFindABoundOptimum) {
  // Optimum at x = 7, outside [-5, 5]: the reflected samples converge on the bound 5.
  simloid::Setup s = CmaSetup(7, 3);
  const std::vector<Gene> layout = Layout(5, -5, 5, 0);
  auto opt = MakeOptimizer(s, layout, {});
  ASSERT_TRUE(opt.ok());
  double best = INFINITY;
  for (uint64_t g = 0; g < 300; ++g) {
    auto gen = (*opt)->Ask(g);
    ASSERT_TRUE(gen.ok());
    std::vector<std::vector<double>> genomes;
    std::vector<double> fitness;
    for (const Individual& i : *gen) {
      double f = 0;
      for (double v : i.genome) {
        ASSERT_GE(v, -5);
        ASSERT_LE(v, 5);
        f += (v - 7) * (v - 7);
      }
      best = std::min(best, f);
      genomes.push_back(i.genome);
      fitness.push_back(-f);
    }
    (*opt)->Tell(g, genomes, fitness);
    if (!(*opt)->Stop().empty()) break;
  }
  EXPECT_NEAR(best, 5 * 4.0, 1e-6);
}

// A run that saves its state after every Ask and continues in a fresh optimizer must have the
// bits of one that never stopped: that is what the master relies on after kill -9.
TEST(CmaEsTest, SaveLoadContinuesBitForBit) {
  for (bool separable : {false, true}) {
    simloid::Setup s = CmaSetup(8, 1);
    s.mutable_evolution()->mutable_cma_es()->set_restarts(CmaEs::BIPOP);
    s.mutable_evolution()->mutable_cma_es()->set_separable(separable);
    s.mutable_evolution()->mutable_cma_es()->set_tolfun(1e-3);  // restarts early
    const std::vector<Gene> layout = Layout(6, -5, 5, 2);
    auto a = MakeOptimizer(s, layout, {});
    ASSERT_TRUE(a.ok());
    std::unique_ptr<Optimizer> b;
    for (uint64_t g = 0; g < 150; ++g) {
      auto ga = (*a)->Ask(g);
      ASSERT_TRUE(ga.ok());
      const std::string state = (*a)->SaveState();
      auto fresh = MakeOptimizer(s, layout, {});
      ASSERT_TRUE(fresh.ok());
      ASSERT_TRUE((*fresh)->LoadState(state).ok());
      b = std::move(*fresh);
      auto gb = b->Ask(g);
      ASSERT_TRUE(gb.ok());
      ASSERT_EQ(ga->size(), gb->size());
      std::vector<std::vector<double>> genomes;
      std::vector<double> fitness;
      for (size_t k = 0; k < ga->size(); ++k) {
        ASSERT_EQ(std::memcmp((*ga)[k].genome.data(), (*gb)[k].genome.data(),
                              sizeof(double) * layout.size()),
                  0)
            << "generation " << g << " individual " << k;
        genomes.push_back((*ga)[k].genome);
        fitness.push_back(-Rastrigin((*ga)[k].genome));
      }
      (*a)->Tell(g, genomes, fitness);
      b->Tell(g, genomes, fitness);
      ASSERT_EQ((*a)->SaveState(), b->SaveState()) << "generation " << g;
      if (!(*a)->Stop().empty()) break;
    }
    EXPECT_GT((*a)->Info().restarts, 0u) << "the test should cross a restart";
  }
}

TEST(CmaEsTest, SameSeedSameBitsOtherSeedOtherBits) {
  auto run = [](uint64_t seed) {
    auto opt = MakeOptimizer(CmaSetup(seed, 1), Layout(3, -5, 5, 0), {});
    std::vector<double> all;
    for (uint64_t g = 0; g < 20; ++g) {
      auto gen = (*opt)->Ask(g);
      std::vector<std::vector<double>> genomes;
      std::vector<double> fitness;
      for (const Individual& i : *gen) {
        genomes.push_back(i.genome);
        fitness.push_back(-Sphere(i.genome));
        all.insert(all.end(), i.genome.begin(), i.genome.end());
      }
      (*opt)->Tell(g, genomes, fitness);
    }
    return all;
  };
  const auto a = run(1), b = run(1), c = run(2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)), 0);
}

TEST(CmaEsTest, IncrementalInitSeedsTheMean) {
  simloid::Setup s = CmaSetup(9, 0.1);
  s.mutable_evolution()->mutable_init()->set_type(Init::GENOME_FILE);
  s.mutable_evolution()->mutable_init()->set_genome_file("x.genome");
  const std::vector<Gene> layout = Layout(3, -5, 5, 0);
  const std::vector<double> base = {1, -2, 4};
  auto opt = MakeOptimizer(s, layout, base);
  ASSERT_TRUE(opt.ok());
  auto* cma = dynamic_cast<CmaEsOptimizer*>(opt->get());
  ASSERT_NE(cma, nullptr);
  const std::vector<double> mean = cma->MeanGenome();
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(mean[i], base[i], 1e-12);
  auto wrong = MakeOptimizer(s, layout, std::vector<double>{1, 2});
  ASSERT_TRUE(wrong.ok());
  EXPECT_FALSE((*wrong)->Ask(0).ok());
}

TEST(CmaEsTest, ChangeDuringRunRefusesFieldsThatShapeItsState) {
  simloid::Setup s = CmaSetup(1, 1);
  auto ok = ChangeDuringRun(s, std::vector<std::string>{"evolution.cma_es.max_evaluations=500",
                                                        "evolution.max_generations=7"});
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->evolution().cma_es().max_evaluations(), 500u);
  for (const char* field : {"evolution.cma_es.sigma0=0.5", "evolution.cma_es.lambda=20",
                            "evolution.cma_es.separable=true", "evolution.algorithm=GA",
                            "evolution.gene_mutation_sigma=0.1"}) {
    auto refused = ChangeDuringRun(s, std::vector<std::string>{field});
    ASSERT_FALSE(refused.ok()) << field;
    const std::string& m = refused.error().message;
    EXPECT_NE(m.find("cannot change during a run"), std::string::npos) << m;
    EXPECT_NE(m.find("changeable: evolution.max_generations"), std::string::npos) << m;
    EXPECT_NE(m.find("evolution.cma_es.tolx"), std::string::npos) << m;
  }
}

TEST(CmaEsTest, ForeignStateIsRefused) {
  auto opt = MakeOptimizer(CmaSetup(1, 1), Layout(4, -5, 5, 0), {});
  ASSERT_TRUE(opt.ok());
  EXPECT_FALSE((*opt)->LoadState("not a state").ok());
  auto other = MakeOptimizer(CmaSetup(1, 1), Layout(5, -5, 5, 0), {});
  EXPECT_FALSE((*opt)->LoadState((*other)->SaveState()).ok());
  // GA state is empty; CMA-ES state is not a GA's.
  simloid::Setup ga = DefaultSetup();
  auto g = MakeOptimizer(ga, Layout(4, -5, 5, 0), {});
  ASSERT_TRUE(g.ok());
  EXPECT_TRUE((*g)->LoadState("").ok());
  EXPECT_FALSE((*g)->LoadState((*opt)->SaveState()).ok());
}

}  // namespace
}  // namespace simloid::evo
