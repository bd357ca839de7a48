// What one HTTP request may take of the server before it is answered with an error: time
// for its head and for its body, its header lines and its head's size (GuardedServer holds
// requests to them; `serve --help` names them).
#pragma once

#include <chrono>
#include <cstddef>

namespace lakewatch {

struct RequestLimits {
  // From a request's first byte to the blank line that ends its headers (408 beyond).
  std::chrono::milliseconds head_deadline{10000};
  // From the end of the headers to the body's last byte (408 beyond): 1 MiB in 60 s is a
  // client slower than 17 KB/s.
  std::chrono::milliseconds body_deadline{60000};
  size_t max_header_fields = 100;     // 431 beyond (Apache's LimitRequestFields)
  size_t max_head_bytes = 64 * 1024;  // request line and headers; 414 or 431 beyond
  // A body's bytes as they come on the wire, its chunked framing included (413 beyond): a
  // chunk line (its size and extensions) is read by httplib before any byte of it reaches a
  // route's own cap, so a line that never ends is cut here. Twice the API's 1 MiB body cap.
  size_t max_body_wire_bytes = size_t{2} << 20;
  // Connections one client address may hold open at once (503 beyond, at once, unread):
  // a flood from one address leaves the other threads to everyone else and /healthz.
  size_t max_connections_per_address = 64;
};

}  // namespace lakewatch
