// Status and Result<T>: the channel for what a user can get wrong (a bad file,
// bad JSON, a value out of range). Programmer errors use LW_CHECK instead.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>

namespace lakewatch {

// What kind of failure a Status is, so that callers branch on it (and the HTTP layer maps
// it to a status code once) instead of reading the message.
enum class StatusCode {
  kOk,
  kInvalidArgument,  // the input is wrong: a bad file, key, value or flag (HTTP 400)
  kNotFound,         // what was named does not exist (404)
  kConflict,         // the request clashes with the current state (409)
  kIo,               // a file or database could not be read or written (500)
  kInternal,         // a bug or a broken invariant (500)
};

class [[nodiscard]] Status {
 public:
  static Status Ok() { return Status(); }
  // What a user can get wrong; the other factories say which other kind of failure it is.
  static Status Error(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  static Status NotFound(std::string message) {
    return Status(StatusCode::kNotFound, std::move(message));
  }
  static Status Conflict(std::string message) {
    return Status(StatusCode::kConflict, std::move(message));
  }
  static Status IoError(std::string message) { return Status(StatusCode::kIo, std::move(message)); }
  static Status Internal(std::string message) {
    return Status(StatusCode::kInternal, std::move(message));
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  // The one-line message that names what was wrong. Empty when ok().
  const std::string& message() const { return message_; }
  // The same failure with "context: " before its message (ok stays ok).
  Status WithContext(const std::string& context) const {
    return ok() ? *this : Status(code_, context + ": " + message_);
  }

 private:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

template <typename T>
class [[nodiscard]] Result {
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

// Returns the Status of `expr` from the enclosing function when it is an error.
#define LW_RETURN_IF_ERROR(expr)      \
  do {                                \
    ::lakewatch::Status _st = (expr); \
    if (!_st.ok()) return _st;        \
  } while (0)
