// Server-generated resource ids ("m-" or "j-" or "a-" and 16 hex digits) and list
// pagination. An id from a URL is checked against this exact shape before it is used
// anywhere, so no path or SQL trick can ride in on it.
#pragma once

#include <cstdint>
#include <string>

#include "api/page.h"
#include "core/status.h"

namespace lakewatch {

// A fresh random id with the given one-letter prefix.
std::string NewId(char prefix);
bool IsValidId(const std::string& id, char prefix);

// Page tokens are opaque to clients; here they are the last row's sequence number.
std::string PageToken(int64_t seq);
// Refuses anything but a token made by PageToken (empty: the first page).
Result<int64_t> ParsePageToken(const std::string& token);
// `limit` query parameter: 1..100, default 20.
Result<int> ParseLimit(const std::string& text);
// `order` query parameter: "oldest" (the default) or "newest".
Result<ListOrder> ParseListOrder(const std::string& text);

}  // namespace lakewatch
