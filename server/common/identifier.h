// Server-generated resource ids ("m-" or "j-" or "a-" and 16 hex digits) and list
// pagination. An id from a URL is checked against this exact shape before it is used
// anywhere, so no path or SQL trick can ride in on it.
#pragma once

#include <cstdint>
#include <string>

namespace lakewatch {

// A fresh random id with the given one-letter prefix.
std::string NewId(char prefix);
bool IsValidId(const std::string& id, char prefix);

// Page tokens are opaque to clients; here they are the last row's sequence number.
std::string PageToken(int64_t seq);
// Throws ApiError 400 for anything but a token made by PageToken (empty: the first page).
int64_t ParsePageToken(const std::string& token);
// `limit` query parameter: 1..100, default 20; throws ApiError 400 otherwise.
int ParseLimit(const std::string& text);

}  // namespace lakewatch
