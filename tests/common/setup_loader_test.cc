#include "common/setup_loader.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace simloid {
namespace {

namespace fs = std::filesystem;

class SetupLoaderTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    fs::path dir = fs::temp_directory_path() / ("simloid_setup_test_" + std::to_string(::getpid()));
    fs::path p = dir / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
};

TEST_F(SetupLoaderTest, DefaultsAreValid) {
  EXPECT_TRUE(ValidateSetup(DefaultSetup(), "defaults").ok());
  auto s = LoadSetup({});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->evolution().population(), 50u);
  EXPECT_DOUBLE_EQ(s->task().init_seconds(), 1.0);
}

TEST_F(SetupLoaderTest, FileOverridesDefaultsIncludingZero) {
  auto path = Write("zero.pbtxt", "task { init_seconds: 0 episode_seconds: 3 }\n");
  auto s = LoadSetup({path, {}});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->task().init_seconds(), 0.0);
  EXPECT_EQ(s->task().episode_seconds(), 3.0);
  EXPECT_EQ(s->task().fall_drop_m(), 0.10);  // untouched default survives
  EXPECT_EQ(s->name(), "zero");              // named after the file
}

TEST_F(SetupLoaderTest, UnknownFieldNamesFileLineColumnAndPath) {
  auto path = Write("unknown.pbtxt", "seed: 3\ntask {\n  episode_secs: 10\n}\n");
  auto s = LoadSetup({path, {}});
  ASSERT_FALSE(s.ok());
  const std::string& m = s.error().message;
  EXPECT_NE(m.find(path + ":3:"), std::string::npos) << m;
  EXPECT_NE(m.find("task.episode_secs"), std::string::npos) << m;
  EXPECT_NE(m.find("episode_seconds"), std::string::npos) << m;  // says what was expected
}

TEST_F(SetupLoaderTest, OutOfRangeValueNamesItsLocation) {
  auto path = Write("range.pbtxt", "simulation {\n  step_seconds: 0.5\n}\n");
  auto s = LoadSetup({path, {}});
  ASSERT_FALSE(s.ok());
  const std::string& m = s.error().message;
  EXPECT_NE(m.find(path + ":2:3"), std::string::npos) << m;
  EXPECT_NE(m.find("simulation.step_seconds"), std::string::npos) << m;
  EXPECT_NE(m.find("[0.005, 0.02]"), std::string::npos) << m;
  EXPECT_NE(m.find("got 0.5"), std::string::npos) << m;
}

TEST_F(SetupLoaderTest, SyntaxErrorIsReported) {
  auto path = Write("syntax.pbtxt", "task {\n  episode_seconds: ten\n}\n");
  auto s = LoadSetup({path, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(path + ":2:"), std::string::npos) << s.error().message;
}

TEST_F(SetupLoaderTest, MissingFile) {
  auto s = LoadSetup({"/nonexistent/x.pbtxt", {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("/nonexistent/x.pbtxt"), std::string::npos);
}

TEST_F(SetupLoaderTest, OverridesApplyInOrderAndAreChecked) {
  auto s = LoadSetup(
      {"",
       {"seed=7", "task.episode_seconds=10", "evolution.padding=COPY",
        "simulation.floor.type=ROUGH", "controller.pose.angles_rad.r_knee=0.5", "seed=9"}});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->seed(), 9u);
  EXPECT_EQ(s->task().episode_seconds(), 10.0);
  EXPECT_EQ(s->evolution().padding(), Evolution::COPY);
  EXPECT_EQ(s->simulation().floor().type(), Floor::ROUGH);
  EXPECT_EQ(s->controller().pose().angles_rad().at("r_knee"), 0.5);

  for (const char* bad :
       {"task.episode_secs=1", "task=1", "seed=abc", "seed=-1", "evolution.padding=SOMETIMES",
        "nonsense", "task.type.x=1", "simulation.step_seconds=1"}) {
    auto r = LoadSetup({"", {bad}});
    ASSERT_FALSE(r.ok()) << bad;
    std::string field = std::string(bad).substr(0, std::string(bad).find('='));
    EXPECT_NE(r.error().message.find("--set"), std::string::npos) << r.error().message;
  }
  auto r = LoadSetup({"", {"simulation.step_seconds=1"}});
  EXPECT_NE(r.error().message.find("simulation.step_seconds"), std::string::npos);
}

// Repeated scalar fields take a list in the file's own syntax and replace what the file held;
// a bad list is refused naming the override.
TEST_F(SetupLoaderTest, RepeatedFieldsTakeAListFromSet) {
  const std::string file = Write("lists.pbtxt",
                                 "controller { type: \"sine\" sine { steer: \"knee\" } }\n"
                                 "randomization { step_seconds: [0.01, 0.02] }\n");
  auto s =
      LoadSetup({file,
                 {"controller.sine.steer=[\"hip_yaw\", \"hip_pitch\"]",
                  "randomization.step_seconds=0.01", "randomization.floor_types=[FLAT, ROUGH]"}});
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_EQ(s->controller().sine().steer_size(), 2);
  EXPECT_EQ(s->controller().sine().steer(0), "hip_yaw");
  EXPECT_EQ(s->controller().sine().steer(1), "hip_pitch");
  ASSERT_EQ(s->randomization().step_seconds_size(), 1);
  EXPECT_EQ(s->randomization().step_seconds(0), 0.01);
  EXPECT_EQ(s->randomization().floor_types_size(), 2);
  auto cleared = LoadSetup({file, {"controller.sine.steer=[]"}});
  ASSERT_TRUE(cleared.ok()) << cleared.error().message;
  EXPECT_EQ(cleared->controller().sine().steer_size(), 0);

  auto unquoted = LoadSetup({file, {"controller.sine.steer=[hip_yaw]"}});
  ASSERT_FALSE(unquoted.ok());
  EXPECT_NE(unquoted.error().message.find("--set controller.sine.steer=[hip_yaw]: expected a list "
                                          "such as [\"a\", \"b\"] for SineParams.steer"),
            std::string::npos)
      << unquoted.error().message;
  // The list's values meet the same checks as the file's.
  auto too_long = LoadSetup({file, {"randomization.step_seconds=[0.5]"}});
  ASSERT_FALSE(too_long.ok());
  EXPECT_NE(too_long.error().message.find("randomization.step_seconds"), std::string::npos)
      << too_long.error().message;
}

// Issue 7: a range with min > max, K = 0 and a quantile outside [0, 1] name file:line.
TEST_F(SetupLoaderTest, RandomizationAndEvaluationBadInputNamesFileLine) {
  auto bad_range =
      Write("range_order.pbtxt", "randomization {\n  floor_mu { min: 0.9 max: 0.5 }\n}\n");
  auto s = LoadSetup({bad_range, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(bad_range + ":2:14"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("randomization.floor_mu.min"), std::string::npos)
      << s.error().message;
  auto k0 = Write("k0.pbtxt", "evaluation {\n  episodes: 0\n}\n");
  s = LoadSetup({k0, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(k0 + ":2:3"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("evaluation.episodes"), std::string::npos) << s.error().message;
  auto q = Write("q.pbtxt", "evaluation {\n  aggregate: QUANTILE\n  quantile: 1.5\n}\n");
  s = LoadSetup({q, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(q + ":3:3"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("[0, 1]"), std::string::npos) << s.error().message;
  // A good section loads, and the shipped suite is valid.
  auto good =
      Write("good.pbtxt",
            "randomization { floor_mu { min: 0.5 max: 0.9 } floor_types: [FLAT, ROUGH] }\n");
  EXPECT_TRUE(LoadSetup({good, {}}).ok());
  auto suite = LoadSetup({std::string(SIMLOID_SOURCE_DIR) + "/deploy/suites/standard.pbtxt", {}});
  EXPECT_TRUE(suite.ok()) << (suite.ok() ? "" : suite.error().message);
}

// randomization_suite: the suite's ranges are copied in, the path cleared, so the stored setup
// needs no file; beside ranges of the setup's own, a missing file or a suite without ranges it
// is refused, naming the setup.
TEST_F(SetupLoaderTest, RandomizationSuiteIsCopiedInOrRefused) {
  Write("suites/lab.pbtxt",
        "name: \"lab\"\nrandomization { floor_mu { min: 0.6 max: 1.0 } "
        "latency_steps { min: 0 max: 2 } }\n");
  auto with_suite = Write("with_suite.pbtxt", "randomization_suite: \"suites/lab.pbtxt\"\n");
  auto s = LoadSetup({with_suite, {}});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->randomization().floor_mu().min(), 0.6);
  EXPECT_EQ(s->randomization().latency_steps().max(), 2);
  EXPECT_TRUE(s->randomization_suite().empty());
  EXPECT_EQ(SetupToText(*s).find("randomization_suite"), std::string::npos);
  EXPECT_EQ(s->name(), "with_suite");  // only the ranges come from the suite

  auto both = Write("both.pbtxt",
                    "randomization_suite: \"suites/lab.pbtxt\"\n"
                    "randomization { floor_mu { min: 0.5 max: 0.9 } }\n");
  s = LoadSetup({both, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(both + ": randomization_suite \"suites/lab.pbtxt\" and a "
                                          "randomization section: expected one of them"),
            std::string::npos)
      << s.error().message;
  auto missing = Write("missing.pbtxt", "randomization_suite: \"no/such.pbtxt\"\n");
  s = LoadSetup({missing, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(missing + ": randomization_suite: no file \"no/such.pbtxt\""),
            std::string::npos)
      << s.error().message;
  Write("suites/empty.pbtxt", "name: \"no ranges\"\n");
  auto empty = Write("empty_suite.pbtxt", "randomization_suite: \"suites/empty.pbtxt\"\n");
  s = LoadSetup({empty, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("expected a randomization section of its own"),
            std::string::npos)
      << s.error().message;
  // A suite that names a suite (here itself) is refused, not followed round the loop.
  auto loop = Write("suites/loop.pbtxt", "randomization_suite: \"loop.pbtxt\"\n");
  s = LoadSetup({loop, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(loop + ": randomization_suite: " + loop +
                                   ": randomization_suite in a suite file"),
            std::string::npos)
      << s.error().message;
  // A bad range inside the suite names the suite's file and line.
  Write("suites/bad.pbtxt", "randomization {\n  floor_mu { min: 0.9 max: 0.5 }\n}\n");
  auto bad = Write("bad_suite.pbtxt", "randomization_suite: \"suites/bad.pbtxt\"\n");
  s = LoadSetup({bad, {}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("suites/bad.pbtxt:2:14"), std::string::npos)
      << s.error().message;
}

TEST_F(SetupLoaderTest, CrossFieldRules) {
  auto r = LoadSetup({"", {"evolution.selection=60"}});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("evolution.selection"), std::string::npos);
}

// Bad algorithm input names the field and, where it came from a file, file:line:col.
TEST_F(SetupLoaderTest, AlgorithmFieldsAreChecked) {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"evolution {\n  algorithm: SIMPLEX\n}\n", "algorithm"},
      {"evolution {\n  algorithm: CMA_ES\n  cma_es { lambda: 1 }\n}\n",
       ":3:12: evolution.cma_es.lambda: expected 0 (4 + floor(3 ln n)) or at least 2, got 1"},
      {"evolution {\n  algorithm: CMA_ES\n  cma_es { sigma0: 0 }\n}\n",
       ":3:12: evolution.cma_es.sigma0: expected a step size greater than 0"},
      {"evolution {\n  algorithm: CMA_ES\n  cma_es { sigma0: -1 }\n}\n",
       "evolution.cma_es.sigma0: expected a value in [0, 10], got -1"},
      {"evolution {\n  cma_es { sigma0: 0.2 }\n}\n",
       ":2:12: evolution.cma_es.sigma0: expected no CMA-ES field when evolution.algorithm is GA"},
      {"evolution {\n  algorithm: CMA_ES\n  selection: 3\n}\n",
       ":3:3: evolution.selection: expected no GA field when evolution.algorithm is CMA_ES"},
      {"evolution {\n  algorithm: CMA_ES\n  init { sigma: 0.5 }\n}\n",
       "evolution.init.sigma: expected no init.sigma when evolution.algorithm is CMA_ES"},
      {"evolution {\n  algorithm: CMA_ES\n  cma_es { lambda: 6 mu: 7 }\n}\n",
       "evolution.cma_es.mu: expected at most evolution.cma_es.lambda (6), got 7"},
  };
  for (const Case& c : cases) {
    auto path = Write("algorithm.pbtxt", c.text);
    auto s = LoadSetup({path, {}});
    ASSERT_FALSE(s.ok()) << c.text;
    EXPECT_NE(s.error().message.find(c.expect), std::string::npos)
        << c.text << " -> " << s.error().message;
  }
  // The same from --set, named as the override.
  auto s = LoadSetup({"", {"evolution.algorithm=CMA_ES", "evolution.cma_es.lambda=1"}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("--set evolution.cma_es.lambda"), std::string::npos)
      << s.error().message;
  // A valid CMA-ES setup, and a dumped one (every field written) loads again.
  auto ok = LoadSetup({"",
                       {"evolution.algorithm=CMA_ES", "evolution.cma_es.sigma0=0.2",
                        "evolution.cma_es.restarts=BIPOP"}});
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  auto dumped = Write("dumped.pbtxt", SetupToText(*ok));
  EXPECT_TRUE(LoadSetup({dumped, {}}).ok());
  EXPECT_TRUE(LoadSetup({Write("ga.pbtxt", SetupToText(DefaultSetup())), {}}).ok());
}

// A sine gait under CMA-ES at the default sigma0 runs for hours and stays near the start; the
// master warns when it adds such a run, and only then (the measured-good 0.01, the GA, and the
// neural controller, whose genes 0.3 was not measured against, get no warning).
TEST_F(SetupLoaderTest, AdvisesAgainstAWideSigma0OnTheSineController) {
  auto Advice = [](std::vector<std::string> overrides) {
    overrides.insert(overrides.begin(), "controller.type=sine");
    auto s = LoadSetup({"", overrides});
    EXPECT_TRUE(s.ok()) << s.error().message;
    return s.ok() ? SetupAdvisories(*s) : std::vector<std::string>{};
  };
  const auto wide = Advice({"evolution.algorithm=CMA_ES"});
  ASSERT_EQ(wide.size(), 1u);
  EXPECT_NE(wide[0].find("evolution.cma_es.sigma0 0.3 on the sine controller"), std::string::npos)
      << wide[0];
  EXPECT_EQ(Advice({"evolution.algorithm=CMA_ES", "evolution.cma_es.sigma0=0.05"}).size(), 1u);
  EXPECT_TRUE(Advice({"evolution.algorithm=CMA_ES", "evolution.cma_es.sigma0=0.01"}).empty());
  EXPECT_TRUE(Advice({}).empty());
  auto neural =
      LoadSetup({"", {"controller.type=neural_oscillator", "evolution.algorithm=CMA_ES"}});
  ASSERT_TRUE(neural.ok()) << neural.error().message;
  EXPECT_TRUE(SetupAdvisories(*neural).empty());
  EXPECT_TRUE(SetupAdvisories(DefaultSetup()).empty());
}

// A thesis setup switched to CMA-ES keeps the GA's generation limit (a1-sine-n2: 55,066): the
// master says the run has no evaluation budget; a budget, a target or a short limit silences it.
TEST_F(SetupLoaderTest, AdvisesABudgetWhenCmaEsInheritsAThesisGenerationLimit) {
  const std::string a1 = std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/a1-sine-n2.pbtxt";
  auto Advice = [&](std::vector<std::string> overrides) {
    overrides.insert(overrides.begin(), "evolution.algorithm=CMA_ES");
    overrides.push_back("evolution.cma_es.sigma0=0.01");  // no sigma0 advice in the way
    auto s = LoadSetup({a1, overrides});
    EXPECT_TRUE(s.ok()) << s.error().message;
    return s.ok() ? SetupAdvisories(*s) : std::vector<std::string>{};
  };
  const auto unbounded = Advice({});
  ASSERT_EQ(unbounded.size(), 1u);
  EXPECT_NE(unbounded[0].find("stops only at evolution.max_generations 55066"), std::string::npos)
      << unbounded[0];
  EXPECT_TRUE(Advice({"evolution.cma_es.max_evaluations=5000"}).empty());
  EXPECT_TRUE(Advice({"evolution.max_generations=100"}).empty());
  EXPECT_TRUE(
      Advice({"evolution.has_target_fitness=true", "evolution.target_fitness=3.18"}).empty());
  // The GA is what the limit was sized for.
  auto ga = LoadSetup({a1, {}});
  ASSERT_TRUE(ga.ok()) << ga.error().message;
  EXPECT_TRUE(SetupAdvisories(*ga).empty());
}

// A run page lists only what the run's algorithm reads: no population of 50 on a CMA-ES run,
// no cma_es block on a GA run.
TEST_F(SetupLoaderTest, EvolutionInForceListsOnlyTheAlgorithmsFields) {
  auto cma = LoadSetup({"", {"evolution.algorithm=CMA_ES", "evolution.cma_es.sigma0=0.02"}});
  ASSERT_TRUE(cma.ok()) << cma.error().message;
  const std::string cma_text = EvolutionInForceText(cma->evolution());
  for (const char* absent : {"population:", "selection:", "padding:", "mutation", "  sigma:"})
    EXPECT_EQ(cma_text.find(absent), std::string::npos) << absent << " in\n" << cma_text;
  for (const char* present : {"algorithm: CMA_ES", "cma_es {", "sigma0: 0.02", "init {", "mean:"})
    EXPECT_NE(cma_text.find(present), std::string::npos) << present << " not in\n" << cma_text;
  const std::string ga_text = EvolutionInForceText(DefaultSetup().evolution());
  EXPECT_EQ(ga_text.find("cma_es"), std::string::npos) << ga_text;
  for (const char* present : {"population: 50", "selection: 15", "gene_mutation_sigma:", "sigma:"})
    EXPECT_NE(ga_text.find(present), std::string::npos) << present << " not in\n" << ga_text;
}

TEST_F(SetupLoaderTest, DumpRoundTripsAndHashIsStable) {
  auto s = LoadSetup(
      {"", {"seed=42", "controller.pose.angles_rad.l_knee=-0.25", "simulation.cfm=1e-7"}});
  ASSERT_TRUE(s.ok());
  std::string text = SetupToText(*s);
  // Every field is written, defaults too.
  EXPECT_NE(text.find("init_seconds: 1"), std::string::npos) << text;
  EXPECT_NE(text.find("bounce: 0"), std::string::npos) << text;
  auto back = ParseSetupText(text, "dump");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(SetupToText(*back), text);
  EXPECT_EQ(SetupHash(*back), SetupHash(*s));
  auto other = LoadSetup({"", {"seed=43"}});
  EXPECT_NE(SetupHash(*other), SetupHash(*s));
}

TEST_F(SetupLoaderTest, ShippedModelStaysRelative) {
  auto s = LoadSetup({});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->robot().model(), "bioloid.urdf");
  EXPECT_EQ(ResolveModelPath("bioloid.urdf"), ModelsDirectory() + "/bioloid.urdf");
}

}  // namespace
}  // namespace simloid
