#include "common/genome_file.h"

#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "common/seeds.h"
#include "tests/scratch_dir.h"

namespace simloid {
namespace {

TEST(GenomeFileTest, RoundTripsBitForBit) {
  std::vector<double> g = {0.1, -3.141592653589793, 1e-300, 2.0 / 3.0, 0, -0.0, 12345.6789};
  auto path = testing_support::ScratchPath("round_trip.genome");
  ASSERT_TRUE(WriteGenomeFile(path, g, "test genome\nsecond line").ok());
  auto back = ReadGenomeFile(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), g.size());
  EXPECT_EQ(std::memcmp(back->data(), g.data(), g.size() * sizeof(double)), 0);
}

TEST(GenomeFileTest, CommentsAndWhitespace) {
  auto g = ParseGenomeText("# header\n1 2\t3 # trailing\n\n  4e-1\n", "x");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(*g, (std::vector<double>{1, 2, 3, 0.4}));
}

TEST(GenomeFileTest, BadNumberNamesLine) {
  auto g = ParseGenomeText("1 2\n3 x4\n", "g.genome");
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message.find("g.genome:2"), std::string::npos) << g.error().message;
  EXPECT_FALSE(ParseGenomeText("# only a comment\n", "e").ok());
  EXPECT_FALSE(ParseGenomeText("nan", "e").ok());
  EXPECT_FALSE(ReadGenomeFile("/nonexistent.genome").ok());
}

TEST(SeedsTest, DerivationSeparatesStreams) {
  EXPECT_NE(DeriveSeed(1, 0, 0, kSeedPurposeInit), DeriveSeed(1, 0, 0, kSeedPurposeBreed));
  EXPECT_NE(DeriveSeed(1, 0, 1, kSeedPurposeInit), DeriveSeed(1, 1, 0, kSeedPurposeInit));
  EXPECT_EQ(DeriveSeed(5, 6, 7, 8), DeriveSeed(5, 6, 7, 8));
  static_assert(DeriveSeed(1, 2, 3, 4) == DeriveSeed(1, 2, 3, 4));
}

}  // namespace
}  // namespace simloid
