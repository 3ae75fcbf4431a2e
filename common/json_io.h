#pragma once
// JSON is nlohmann::ordered_json (Debian's nlohmann-json3-dev): objects keep insertion order, so
// every --json output and HTTP reply lists its keys in the order the code sets them, stable and
// diffable. Integers stay integers (a uint64 is written exactly); doubles are written in the
// shortest form that reads back to the same bits (an integral double keeps a ".0": 2.0, the
// same number to every reader); NaN and infinities become null.
//
// The helpers hold the policies every caller shares: text from outside (a run name, a file
// path) may be invalid UTF-8 and must not throw out of a daemon, and a parse error is an Error
// naming the line, column and what was expected, not an exception.
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common/status.h"

namespace simloid {

using Json = nlohmann::ordered_json;

// indent < 0: one line, no spaces ({"a":1,"b":[2,3]}); otherwise that many spaces a level with
// "key": value. Invalid UTF-8 bytes are written as U+FFFD.
std::string DumpJson(const Json& value, int indent = 2);

// The member `key` of an object; nullptr when absent or when `object` is not an object, so code
// reading another process's document checks what it got instead of throwing.
const Json* Member(const Json& object, std::string_view key);

// One JSON document (surrounding whitespace allowed, nothing else after it).
Result<Json> ParseJson(std::string_view text);

}  // namespace simloid
