// Status and Result<T>: the channel for what a user can get wrong (a bad file,
// bad JSON, a value out of range). Programmer errors use LW_CHECK instead.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>

namespace lakewatch {

class Status {
 public:
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return !message_.has_value(); }
  // The one-line message that names what was wrong. Empty when ok().
  const std::string& message() const {
    static const std::string kEmpty;
    return message_ ? *message_ : kEmpty;
  }

 private:
  Status() = default;
  explicit Status(std::string message) : message_(std::move(message)) {}
  std::optional<std::string> message_;
};

template <typename T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}       // NOLINT: implicit by design
  Result(Status error) : error_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return error_; }
  const std::string& message() const { return error_.message(); }
  T& value() { return *value_; }
  const T& value() const { return *value_; }
  T&& take() { return std::move(*value_); }

 private:
  std::optional<T> value_;
  Status error_ = Status::Ok();
};

[[noreturn]] inline void CheckFailed(const char* file, int line, const char* what) {
  std::fprintf(stderr, "lakewatch: internal error at %s:%d: check failed: %s\n", file, line, what);
  std::abort();
}

}  // namespace lakewatch

// Always-on check for programmer errors (never for user input).
#define LW_CHECK(cond) ((cond) ? (void)0 : ::lakewatch::CheckFailed(__FILE__, __LINE__, #cond))
