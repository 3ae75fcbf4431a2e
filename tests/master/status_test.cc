#include "master/broker/status.h"

#include <gtest/gtest.h>

namespace simloid::master {
namespace {

store::RunRecord Running(const std::string& evolution, uint64_t generation, uint64_t evaluations,
                         double evals_per_second, const std::string& more_setup = "") {
  store::RunRecord r;
  r.name = "r";
  r.setup_text =
      "name: \"r\" controller { type: \"sine\" } task { type: \"sphere\" } evolution { " +
      evolution + " } " + more_setup;
  r.generation = generation;
  r.evaluations = evaluations;
  r.evals_per_second = evals_per_second;
  return r;
}

// The GA's generation limit is the only one it has: (60 - 10) generations of 35 new
// individuals at 5/s.
TEST(RunStatus, GaTimeToLimitCountsTheGenerationsLeft) {
  const RunStatus s =
      RunStatusFromRecord(Running("population: 50 selection: 15 max_generations: 60", 10, 350, 5));
  ASSERT_TRUE(s.seconds_to_limit.has_value());
  EXPECT_DOUBLE_EQ(*s.seconds_to_limit, 50 * 35 / 5.0);
}

// A CMA-ES run with an evaluation budget ends at the budget, not at a generation limit that
// it will never reach: 2,000 evaluations left at 4/s.
TEST(RunStatus, CmaEsTimeToLimitIsTheEvaluationBudgetWhenThatComesFirst) {
  const std::string cma =
      "algorithm: CMA_ES max_generations: 100000 init { type: GAUSSIAN } "
      "cma_es { sigma0: 0.1 max_evaluations: 3000 }";
  RunStatus s = RunStatusFromRecord(Running(cma, 99, 1000, 4));
  ASSERT_TRUE(s.seconds_to_limit.has_value());
  EXPECT_DOUBLE_EQ(*s.seconds_to_limit, 500);
  // Past the budget (the last generation finishing): nothing left, never negative.
  s = RunStatusFromRecord(Running(cma, 99, 3010, 4));
  ASSERT_TRUE(s.seconds_to_limit.has_value());
  EXPECT_EQ(*s.seconds_to_limit, 0);
  // A generation limit that comes first ends it instead, as the text table says: (20 - 9)
  // generations of 10 (100 evaluations in 10 generations) at 4/s.
  const std::string short_cma =
      "algorithm: CMA_ES max_generations: 20 init { type: GAUSSIAN } "
      "cma_es { sigma0: 0.1 max_evaluations: 3000 }";
  s = RunStatusFromRecord(Running(short_cma, 9, 100, 4));
  ASSERT_TRUE(s.seconds_to_limit.has_value());
  EXPECT_DOUBLE_EQ(*s.seconds_to_limit, 11 * 10 / 4.0);
  // Where the two limits lie a few evaluations apart, the time follows the limit the text table
  // names (20 generations of 10 = 200 evaluations before the budget of 205), not whichever time
  // looks shorter: the budget's 105 evaluations left would read 26.25 s, under the generation
  // limit's 27.5 s, and the table and the time would name different limits.
  const std::string close_cma =
      "algorithm: CMA_ES max_generations: 20 init { type: GAUSSIAN } "
      "cma_es { sigma0: 0.1 max_evaluations: 205 }";
  s = RunStatusFromRecord(Running(close_cma, 9, 100, 4));
  ASSERT_TRUE(s.seconds_to_limit.has_value());
  EXPECT_DOUBLE_EQ(*s.seconds_to_limit, 11 * 10 / 4.0);
  EXPECT_FALSE(
      FormatProgress(9, s.max_generations, 100, s.max_evaluations, s.population).budget_ends_first);
}

// The text table shows the limit that ends the run: a CMA-ES budget ("1000/3000" evaluations)
// rather than a generation limit of 100,000 it will never reach; without a budget, the
// generation limit as before, and a budget that a small generation limit beats is still shown.
TEST(RunStatus, TextTableShowsTheLimitThatEndsTheRun) {
  const std::string cma =
      "algorithm: CMA_ES max_generations: 100000 init { type: GAUSSIAN } "
      "cma_es { sigma0: 0.1 max_evaluations: 3000 }";
  const RunStatus budgeted = RunStatusFromRecord(Running(cma, 99, 1000, 4));
  EXPECT_EQ(budgeted.max_evaluations, 3000u);
  const Json doc = StatusDocument({budgeted}, {}, "test");
  EXPECT_EQ(doc["runs"][0]["max_evaluations"], 3000);
  EXPECT_EQ(doc["runs"][0]["episodes_per_evaluation"], 1);
  EXPECT_EQ(RunStatusFromRecord(Running(cma, 99, 1000, 4, "evaluation { episodes: 6 }"))
                .episodes_per_evaluation,
            6u);
  std::string text = FormatStatus(doc);
  EXPECT_NE(text.find(" 99 "), std::string::npos) << text;
  EXPECT_EQ(text.find("/100000"), std::string::npos) << text;
  EXPECT_NE(text.find("1000/3000"), std::string::npos) << text;

  text = FormatStatus(
      StatusDocument({RunStatusFromRecord(
                         Running("population: 50 selection: 15 max_generations: 60", 10, 350, 5))},
                     {}, "test"));
  EXPECT_NE(text.find("10/60"), std::string::npos) << text;
  EXPECT_EQ(text.find("350/"), std::string::npos) << text;

  const std::string short_cma =
      "algorithm: CMA_ES max_generations: 20 init { type: GAUSSIAN } "
      "cma_es { sigma0: 0.1 max_evaluations: 3000 }";
  text = FormatStatus(
      StatusDocument({RunStatusFromRecord(Running(short_cma, 9, 100, 4))}, {}, "test"));
  EXPECT_NE(text.find("9/20"), std::string::npos) << text;
  EXPECT_NE(text.find("100/3000"), std::string::npos) << text;
}

// The text table's "best" is the run's best so far, not the last generation's (which CMA-ES
// lets fall): 0.318 must show, 0.196 must not.
TEST(RunStatus, TextTableShowsTheBestSoFar) {
  RunStatus s = RunStatusFromRecord(Running("population: 50 selection: 15", 3, 100, 1));
  s.best_fitness = 0.196;
  s.best_so_far = 0.318;
  const std::string text = FormatStatus(StatusDocument({s}, {}, "test"));
  EXPECT_NE(text.find("0.318"), std::string::npos) << text;
  EXPECT_EQ(text.find("0.196"), std::string::npos) << text;
}

// With new worlds each generation the best so far is the luckiest draw: status says so under
// that run and in its JSON, and says nothing of the kind for a run that keeps its worlds. New
// seeds alone change nothing on a flat floor without randomized ranges; a rough floor laid out
// from the episode's seed is a new world each generation.
TEST(RunStatus, NoisyRunsBestIsCalledTheLuckiestDraw) {
  const std::string ga = "population: 50 selection: 15";
  const std::string redrawn = ga + " randomize_episodes: true";
  const RunStatus noisy = RunStatusFromRecord(
      Running(redrawn, 3, 200, 1, "randomization { floor_mu { min: 0.6 max: 1.0 } }"));
  const RunStatus fixed = RunStatusFromRecord(
      Running(ga, 3, 100, 1, "randomization { floor_mu { min: 0.6 max: 1.0 } }"));
  EXPECT_TRUE(noisy.noisy_fitness);
  EXPECT_FALSE(fixed.noisy_fitness) << "the same worlds every generation";
  EXPECT_FALSE(RunStatusFromRecord(Running(redrawn, 3, 200, 1)).noisy_fitness)
      << "new seeds, but nothing that a seed draws";
  EXPECT_TRUE(RunStatusFromRecord(
                  Running(redrawn, 3, 200, 1, "simulation { floor { type: ROUGH rough_seed: 0 } }"))
                  .noisy_fitness);
  EXPECT_FALSE(RunStatusFromRecord(Running(redrawn, 3, 200, 1,
                                           "simulation { floor { type: ROUGH rough_seed: 5 } }"))
                   .noisy_fitness)
      << "a rough floor with its own seed stays the same";
  const Json doc = StatusDocument({noisy}, {}, "test");
  EXPECT_EQ(doc["runs"][0]["noisy_fitness"], true);
  EXPECT_NE(FormatStatus(doc).find("luckiest draw"), std::string::npos) << FormatStatus(doc);
  const std::string fixed_text = FormatStatus(StatusDocument({fixed}, {}, "test"));
  EXPECT_EQ(fixed_text.find("luckiest"), std::string::npos) << fixed_text;
}

}  // namespace
}  // namespace simloid::master
