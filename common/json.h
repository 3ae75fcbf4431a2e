#pragma once
// A small JSON value with a writer and a parser: enough for --json outputs and for tests that
// read them back. Objects keep insertion order so outputs are stable and diffable.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "common/status.h"

namespace simloid::json {

class Value;
using Array = std::vector<Value>;
using Object = std::vector<std::pair<std::string, Value>>;

class Value {
 public:
  Value() : data_(nullptr) {}
  Value(std::nullptr_t) : data_(nullptr) {}
  Value(bool b) : data_(b) {}
  Value(int v) : data_(static_cast<double>(v)) {}
  Value(int64_t v) : data_(static_cast<double>(v)) {}
  Value(uint64_t v) : data_(static_cast<double>(v)) {}
  Value(double v) : data_(v) {}
  Value(const char* s) : data_(std::string(s)) {}
  Value(std::string s) : data_(std::move(s)) {}
  Value(Array a) : data_(std::move(a)) {}
  Value(Object o) : data_(std::move(o)) {}

  bool is_null() const { return data_.index() == 0; }
  bool is_bool() const { return data_.index() == 1; }
  bool is_number() const { return data_.index() == 2; }
  bool is_string() const { return data_.index() == 3; }
  bool is_array() const { return data_.index() == 4; }
  bool is_object() const { return data_.index() == 5; }

  bool as_bool() const { return std::get<1>(data_); }
  double as_number() const { return std::get<2>(data_); }
  const std::string& as_string() const { return std::get<3>(data_); }
  const Array& as_array() const { return std::get<4>(data_); }
  Array& as_array() { return std::get<4>(data_); }
  const Object& as_object() const { return std::get<5>(data_); }
  Object& as_object() { return std::get<5>(data_); }

  // Object member lookup; nullptr when absent or not an object.
  const Value* find(std::string_view key) const;
  // Appends (or replaces) a member; REQUIRES: is_object().
  Value& set(std::string key, Value v);

 private:
  std::variant<std::nullptr_t, bool, double, std::string, Array, Object> data_;
};

// Numbers are written with 17 significant digits (round-trip exact); NaN/inf become null.
// indent < 0: one line.
std::string Dump(const Value& value, int indent = 2);
Result<Value> Parse(std::string_view text);

}  // namespace simloid::json
