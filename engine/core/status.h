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
  kUnauthenticated,  // the caller did not show the credentials it needs (401)
  kNotFound,         // what was named does not exist (404)
  kConflict,         // the request clashes with the current state (409)
  kExhausted,        // a limit is reached: too many at once, a full queue (429)
  kUnavailable,      // a part of the system cannot serve now; retrying may work (503)
  kIo,               // a file or database could not be read or written (500)
  kInternal,         // a bug or a broken invariant (500)
};

class [[nodiscard]] Status {
 public:
  static Status Ok() { return Status(); }
  // What a user can get wrong; the other factories say which other kind of failure it is.
  static Status InvalidArgument(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  static Status NotFound(std::string message) {
    return Status(StatusCode::kNotFound, std::move(message));
  }
  static Status Unauthenticated(std::string message) {
    return Status(StatusCode::kUnauthenticated, std::move(message));
  }
  static Status Conflict(std::string message) {
    return Status(StatusCode::kConflict, std::move(message));
  }
  static Status Exhausted(std::string message) {
    return Status(StatusCode::kExhausted, std::move(message));
  }
  static Status Unavailable(std::string message) {
    return Status(StatusCode::kUnavailable, std::move(message));
  }
  static Status IoError(std::string message) { return Status(StatusCode::kIo, std::move(message)); }
  static Status Internal(std::string message) {
    return Status(StatusCode::kInternal, std::move(message));
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  // The one-line message that names what was wrong. Empty when ok().
  const std::string& message() const { return message_; }
  // A stable name of this failure for programs to branch on ("queue_full"); empty: the
  // code says it all.
  const std::string& reason() const { return reason_; }
  // The same failure with "context: " before its message (ok stays ok).
  Status WithContext(const std::string& context) const {
    if (ok()) return *this;
    Status s(code_, context + ": " + message_);
    s.reason_ = reason_;
    return s;
  }
  Status WithReason(std::string reason) const {
    Status s = *this;
    if (!ok()) s.reason_ = std::move(reason);
    return s;
  }

 private:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::string reason_;
};

[[noreturn]] inline void CheckFailed(const char* file, int line, const char* what) {
  std::fprintf(stderr, "lakewatch: internal error at %s:%d: check failed: %s\n", file, line, what);
  std::abort();
}

// A value or the Status of why there is none. Reading the value of a failed Result is a
// programmer error, caught here instead of reading an empty optional.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}       // NOLINT: implicit by design
  Result(Status error) : error_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return error_; }
  const std::string& message() const { return error_.message(); }
  T& value() {
    CheckHolds();
    return *value_;
  }
  const T& value() const {
    CheckHolds();
    return *value_;
  }
  T&& take() {
    CheckHolds();
    return std::move(*value_);
  }

 private:
  void CheckHolds() const {
    if (!value_.has_value())
      CheckFailed(__FILE__, __LINE__, ("Result read after: " + error_.message()).c_str());
  }
  std::optional<T> value_;
  Status error_ = Status::Ok();
};

}  // namespace lakewatch

// Always-on check for programmer errors (never for user input).
#define LW_CHECK(cond) ((cond) ? (void)0 : ::lakewatch::CheckFailed(__FILE__, __LINE__, #cond))

// Returns the Status of `expr` from the enclosing function when it is an error.
#define LW_RETURN_IF_ERROR(expr)      \
  do {                                \
    ::lakewatch::Status _st = (expr); \
    if (!_st.ok()) return _st;        \
  } while (0)

// `lhs = value of expr` when the Result `expr` holds one; else returns its Status from the
// enclosing function.
#define LW_CONCAT_INNER_(a, b) a##b
#define LW_CONCAT_(a, b) LW_CONCAT_INNER_(a, b)
#define LW_ASSIGN_OR_RETURN(lhs, expr) \
  LW_ASSIGN_OR_RETURN_IMPL_(LW_CONCAT_(_result_, __LINE__), lhs, expr)
#define LW_ASSIGN_OR_RETURN_IMPL_(result, lhs, expr) \
  auto result = (expr);                              \
  if (!result.ok()) return result.status();          \
  lhs = result.take()
