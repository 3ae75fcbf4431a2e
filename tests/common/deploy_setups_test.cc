// Every shipped setup loads, and the appendix-A setups carry the thesis's numbers.
#include <filesystem>

#include <gtest/gtest.h>

#include "common/setup_loader.h"

namespace simloid {
namespace {

std::string SetupPath(const std::string& name) {
  return std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/" + name + ".pbtxt";
}

TEST(DeploySetupsTest, AllLoad) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups")) {
    if (entry.path().extension() != ".pbtxt") continue;
    auto s = LoadSetup({entry.path().string(), {}});
    EXPECT_TRUE(s.ok()) << entry.path() << ": " << (s.ok() ? "" : s.error().message);
    // A shipped setup is an example users copy: none may carry what the master warns against.
    if (s.ok())
      for (const std::string& advice : SetupAdvisories(*s))
        ADD_FAILURE() << entry.path() << ": " << advice;
    ++count;
  }
  EXPECT_GE(count, 11);
}

TEST(DeploySetupsTest, AppendixANumbers) {
  struct Expect {
    const char* name;
    double step;
    uint32_t selection;
    Evolution::Padding padding;
    double individual_p, gene_p, sigma;
  };
  for (const Expect& e : {
           Expect{"a1-sine-n1", 0.02, 15, Evolution::CROSSOVER, 0.5, 0.2, 0.05},
           Expect{"a1-sine-n2", 0.02, 15, Evolution::CROSSOVER, 0.5, 0.2, 0.05},
           Expect{"a1-sine-n3", 0.02, 15, Evolution::CROSSOVER, 0.5, 0.2, 0.05},
           Expect{"a2-sine-n2-incremental", 0.02, 15, Evolution::COPY, 0.95, 0.1, 0.01},
           Expect{"a2-sine-n3-incremental", 0.02, 15, Evolution::COPY, 0.95, 0.05, 0.008},
           Expect{"a3-neural", 0.01, 15, Evolution::COPY, 0.9, 0.1, 0.01},
           Expect{"a3-neural-symmetric", 0.01, 15, Evolution::COPY, 0.9, 0.1, 0.01},
           Expect{"a3-neural-finetune", 0.005, 5, Evolution::COPY, 0.9, 0.1, 0.001},
           Expect{"a4-turn", 0.01, 15, Evolution::COPY, 0.9, 0.1, 0.01},
           Expect{"a4-rightwards", 0.01, 15, Evolution::COPY, 0.9, 0.1, 0.01},
       }) {
    auto s = LoadSetup({SetupPath(e.name), {}});
    ASSERT_TRUE(s.ok()) << e.name;
    EXPECT_EQ(s->name(), e.name);
    EXPECT_EQ(s->simulation().step_seconds(), e.step) << e.name;
    EXPECT_EQ(s->task().episode_seconds(), 25) << e.name;
    EXPECT_EQ(s->task().init_seconds(), 1) << e.name;
    EXPECT_EQ(s->evolution().population(), 50u) << e.name;
    EXPECT_EQ(s->evolution().selection(), e.selection) << e.name;
    EXPECT_EQ(s->evolution().padding(), e.padding) << e.name;
    EXPECT_EQ(s->evolution().individual_mutation_probability(), e.individual_p) << e.name;
    EXPECT_EQ(s->evolution().gene_mutation_probability(), e.gene_p) << e.name;
    EXPECT_EQ(s->evolution().gene_mutation_sigma(), e.sigma) << e.name;
  }
  auto n2 = LoadSetup({SetupPath("a2-sine-n2-incremental"), {}});
  EXPECT_EQ(n2->evolution().init().type(), Init::RUN_BEST);
  EXPECT_EQ(n2->evolution().init().run(), "a1-sine-n1");
  EXPECT_EQ(n2->evolution().init().sigma(), 0.000001);
  EXPECT_EQ(LoadSetup({SetupPath("a4-turn"), {}})->task().type(), "turn");
  EXPECT_EQ(LoadSetup({SetupPath("a4-rightwards"), {}})->task().type(), "sideways");
}

}  // namespace
}  // namespace simloid
