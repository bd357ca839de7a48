// What the API answers when a request cannot be served: an HTTP status, a stable
// machine-readable code and a sentence naming what was wrong. The services throw it
// (so that every refusal, however deep, reaches the client with its code) and the
// HTTP layer turns it into {"error_code": ..., "message": ...}.
#pragma once

#include <stdexcept>
#include <string>

namespace lakewatch {

struct ApiError : std::runtime_error {
  ApiError(int http_status, std::string error_code, const std::string& message,
           int retry_after_seconds = 0)
      : std::runtime_error(message),
        status(http_status),
        code(std::move(error_code)),
        retry_after(retry_after_seconds) {}
  int status;
  std::string code;
  int retry_after;  // seconds, for 429 and 503; 0: no Retry-After header

  static ApiError InvalidParameter(const std::string& message) {
    return ApiError(400, "invalid_parameter", message);
  }
  static ApiError NotFound(const std::string& message) {
    return ApiError(404, "not_found", message);
  }
  static ApiError Conflict(const std::string& message) {
    return ApiError(409, "conflict", message);
  }
};

}  // namespace lakewatch
