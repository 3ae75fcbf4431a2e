#include "common/json_io.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

namespace simloid {
namespace {

uint64_t Bits(double d) {
  uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

TEST(JsonIoTest, RoundTripKeepsOrderAndExactNumbers) {
  Json v = Json::object();
  v["b"] = 0.1 + 0.2;
  v["a"] = Json::array({1, "x\"y\n", true, nullptr});
  v["nested"] = Json{{"k", -3.5e-300}};
  v["seed"] = std::numeric_limits<uint64_t>::max();  // integers are not squeezed into doubles
  for (int indent : {-1, 2}) {
    auto back = ParseJson(DumpJson(v, indent));
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(DumpJson(*back, -1), DumpJson(v, -1));
    EXPECT_EQ(Bits(back->at("b").get<double>()), Bits(0.1 + 0.2));
    EXPECT_EQ(back->at("seed").get<uint64_t>(), std::numeric_limits<uint64_t>::max());
    EXPECT_EQ(back->begin().key(), "b");
  }
  EXPECT_EQ(DumpJson(v, -1),
            R"({"b":0.30000000000000004,"a":[1,"x\"y\n",true,null],"nested":{"k":-3.5e-300},)"
            R"("seed":18446744073709551615})");
}

// The formats scripts and tests grep for: "key": value with two spaces a level, and one line
// without spaces.
TEST(JsonIoTest, Layout) {
  Json v = Json::object();
  v["state"] = "finished";
  v["list"] = Json::array({1, 2});
  v["empty"] = Json::array();
  EXPECT_EQ(DumpJson(v),
            "{\n  \"state\": \"finished\",\n  \"list\": [\n    1,\n    2\n  ],\n"
            "  \"empty\": []\n}");
  EXPECT_EQ(DumpJson(v, -1), R"({"state":"finished","list":[1,2],"empty":[]})");
}

TEST(JsonIoTest, NonFiniteBecomesNull) {
  EXPECT_EQ(DumpJson(Json(std::nan("")), -1), "null");
  EXPECT_EQ(DumpJson(Json(INFINITY), -1), "null");
}

TEST(JsonIoTest, InvalidUtf8IsReplacedNotThrown) {
  EXPECT_EQ(DumpJson(Json("a\xff"
                          "b"),
                     -1),
            "\"a\xef\xbf\xbd"
            "b\"");
}

TEST(JsonIoTest, RejectsMalformedNamingWhatWasExpected) {
  for (const char* bad : {"{", "[1,", "{\"a\" 1}", "tru", "\"abc", "[1] x", "{1:2}", ""})
    EXPECT_FALSE(ParseJson(bad).ok()) << bad;
  auto e = ParseJson("{\"a\" 1}");
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().message,
            "JSON parse error at line 1, column 6: syntax error while parsing object separator - "
            "unexpected number literal; expected ':'");
}

}  // namespace
}  // namespace simloid
