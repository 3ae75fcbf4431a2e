#pragma once
// Expected failures (bad setup file, bad URDF, bad network input) are values, not exceptions:
// an Error names where it happened (file:line:col or peer) and what was expected, so the
// message a user sees is the one the code wrote. Broken invariants abort instead.
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace simloid {

struct Error {
  std::string message;
};

// A value or an Error. REQUIRES: ok() before value(), !ok() before error().
// [[nodiscard]]: an error that nobody looks at is a bug; a caller that really has nothing to do
// with one says so through IgnoreError() below, which names the reason at the call site.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : data_(std::move(error)) {}  // NOLINT
  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(data_); }
  const T& value() const& { return std::get<0>(data_); }
  T&& value() && { return std::get<0>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  const Error& error() const { return std::get<1>(data_); }

 private:
  std::variant<T, Error> data_;
};

// Result<void>.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT
  static Status Ok() { return Status(); }
  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

inline Error MakeError(std::string message) { return Error{std::move(message)}; }

// The one deliberate sink for a Status nobody can act on (e.g. a ROLLBACK while already
// failing, whose own error would hide the first). `why` documents the reason at the call site.
inline void IgnoreError(const Status& status, const char* why) {
  (void)status;
  (void)why;
}

}  // namespace simloid
