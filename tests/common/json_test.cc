#include "common/json.h"

#include <cmath>

#include <gtest/gtest.h>

namespace simloid::json {
namespace {

TEST(JsonTest, RoundTripKeepsOrderAndExactNumbers) {
  Value v{Object{}};
  v.set("b", 0.1 + 0.2);
  v.set("a", Array{Value(1), Value("x\"y\n"), Value(true), Value(nullptr)});
  v.set("nested", Object{{"k", Value(-3.5e-300)}});
  for (int indent : {-1, 2}) {
    auto back = Parse(Dump(v, indent));
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(Dump(*back, -1), Dump(v, -1));
    EXPECT_EQ(back->find("b")->as_number(), 0.1 + 0.2);  // bit-exact
    EXPECT_EQ(back->as_object().front().first, "b");
  }
}

TEST(JsonTest, NonFiniteBecomesNull) {
  EXPECT_EQ(Dump(Value(std::nan("")), -1), "null");
}

TEST(JsonTest, RejectsMalformed) {
  for (const char* bad : {"{", "[1,", "{\"a\" 1}", "tru", "\"abc", "[1] x", "{1:2}"})
    EXPECT_FALSE(Parse(bad).ok()) << bad;
}

}  // namespace
}  // namespace simloid::json
