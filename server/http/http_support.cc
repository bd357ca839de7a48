// The API server's small HTTP helpers: JSON answers, errors, bodies, query parameters.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include "common/identifier.h"
#include "core/json_file.h"
#include "http/api_server_impl.h"

namespace lakewatch {

using nlohmann::json;

std::string DumpJson(const json& body) {
  return body.dump(-1, ' ', false, json::error_handler_t::replace);
}

void SendJson(httplib::Response& res, const json& body, int status) {
  res.status = status;
  res.set_content(DumpJson(body), "application/json");
}

void SendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message, int retry_after) {
  res.status = status;
  if (retry_after > 0) res.set_header("Retry-After", std::to_string(retry_after));
  if (status == 401) res.set_header("WWW-Authenticate", "Bearer");
  res.set_content(DumpJson(json{{"error_code", code}, {"message", message}}), "application/json");
}

void SendStatus(httplib::Response& res, const Status& failure) {
  struct Answer {
    int status;
    const char* code;
  };
  Answer a{500, "internal"};
  switch (failure.code()) {
    case StatusCode::kInvalidArgument:
      a = {400, "invalid_parameter"};
      break;
    case StatusCode::kUnauthenticated:
      a = {401, "unauthorized"};
      break;
    case StatusCode::kNotFound:
      a = {404, "not_found"};
      break;
    case StatusCode::kConflict:
      a = {409, "conflict"};
      break;
    case StatusCode::kExhausted:
      a = {429, "too_many_requests"};
      break;
    case StatusCode::kUnavailable:
      a = {503, "unavailable"};
      break;
    case StatusCode::kIo:
      // The server's storage: full (507, until space is made), else failing (503, retry).
      if (failure.reason() == "insufficient_storage")
        a = {507, "insufficient_storage"};
      else if (failure.reason() == "storage_failed")
        a = {503, "storage_failed"};
      break;
    case StatusCode::kOk:
    case StatusCode::kInternal:
      break;
  }
  const std::string code = failure.reason().empty() ? a.code : failure.reason();
  // How long a client should wait: a full queue drains in tens of seconds, a mission slot
  // or a renderer in a few, stored missions only once some are deleted.
  int retry_after = 0;
  if (a.status == 429)
    retry_after = code == "queue_full" ? 30 : code == "too_many_missions" ? 60 : 5;
  if (a.status == 503) retry_after = 5;
  if (a.status == 507) retry_after = 60;
  SendError(res, a.status, code, failure.message(), retry_after);
}

Result<json> ParseBody(const httplib::Request& req) {
  if (req.body.empty()) return json::object();
  Result<json> body = ParseJson(req.body, "body");
  if (!body.ok()) return body.status().WithReason("invalid_json");
  return body;
}

Result<int> IntParam(const httplib::Request& req, const std::string& name, int fallback, int lo,
                     int hi) {
  if (!req.has_param(name.c_str())) return fallback;
  const std::string v = req.get_param_value(name.c_str());
  if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos)
    return Status::InvalidArgument(name + ": expected an integer in [" + std::to_string(lo) + ", " +
                                   std::to_string(hi) + "]");
  const int n = std::stoi(v);
  if (n < lo || n > hi)
    return Status::InvalidArgument(name + ": " + v + " is outside [" + std::to_string(lo) + ", " +
                                   std::to_string(hi) + "]");
  return n;
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string SessionCookieValue(const std::string& header) {
  const std::string name = std::string(kSessionCookie) + "=";
  size_t at = 0;
  while (at < header.size()) {
    while (at < header.size() && (header[at] == ' ' || header[at] == ';')) ++at;
    const size_t end = std::min(header.find(';', at), header.size());
    if (header.compare(at, name.size(), name) == 0)
      return header.substr(at + name.size(), end - at - name.size());
    at = end;
  }
  return "";
}

bool ConstantTimeEquals(const std::string& a, const std::string& b) {
  // Every byte of the longer string is looked at whatever the contents.
  const size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= x ^ y;
  }
  return diff == 0;
}

Result<std::string> TileOrigin(const std::string& url) {
  const size_t scheme = url.find("://");
  const std::string name = url.substr(0, scheme == std::string::npos ? 0 : scheme);
  if (name != "http" && name != "https")
    return Status::InvalidArgument("serve: --tiles: expected an http:// or https:// URL template");
  for (const char* part : {"{z}", "{x}", "{y}"})
    if (url.find(part) == std::string::npos)
      return Status::InvalidArgument(std::string("serve: --tiles: the template has no ") + part);
  std::string origin = url.substr(0, url.find('/', scheme + 3));
  if (origin.find_first_of(" ;,'\"") != std::string::npos)
    return Status::InvalidArgument("serve: --tiles: the host holds a character a URL does not");
  if (const size_t s = origin.find("{s}"); s != std::string::npos) origin.replace(s, 3, "*");
  return origin;
}

namespace {

// Seconds since the epoch, or a day as YYYY-MM-DD (its midnight, UTC).
Result<double> TimeParam(const std::string& name, const std::string& v) {
  int y = 0, m = 0, d = 0;
  char tail = 0;
  if (std::sscanf(v.c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &tail) == 3 && v.size() == 10 && m >= 1 &&
      m <= 12 && d >= 1 && d <= 31) {
    std::tm day{};
    day.tm_year = y - 1900;
    day.tm_mon = m - 1;
    day.tm_mday = d;
    return static_cast<double>(timegm(&day));
  }
  char* end = nullptr;
  const double seconds = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(seconds))
    return Status::InvalidArgument(name + ": expected a day (YYYY-MM-DD) or seconds since 1970");
  return seconds;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> ListQueryParameters(
    const ListingColumns& columns) {
  std::string sorts, filters;
  for (const auto& [name, expr] : columns.sortable) sorts += (sorts.empty() ? "" : ", ") + name;
  std::vector<std::pair<std::string, std::string>> out = {
      {"limit", "rows per page, 1 to 100 (20)"},
      {"page_token", "next_page_token of the page before"},
      {"order", "oldest (default) or newest first, when not sorted"},
      {"sort", "a column: " + sorts},
      {"dir", "asc (default) or desc"},
      {"q", "text found in the id, name, notes, tags or the names listed"},
      {"tag", "one tag the run carries"},
      {"archived", "hidden (default), only or all"},
      {"created_after", "a day (YYYY-MM-DD) or seconds since 1970: created then or later"},
      {"created_before", "a day or seconds: created before then"}};
  for (const auto& [name, column] : columns.filters)
    out.emplace_back(name, "only the runs whose " + name + " is this");
  return out;
}

Result<ListQuery> ReadListQuery(const httplib::Request& req, const ListingColumns& columns,
                                const std::vector<std::string>& others) {
  std::vector<std::string> known = {
      "limit", "page_token", "order",    "sort",          "dir",
      "q",     "tag",        "archived", "created_after", "created_before"};
  for (const auto& [name, column] : columns.filters) known.push_back(name);
  known.insert(known.end(), others.begin(), others.end());
  for (const auto& [name, value] : req.params)
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string all;
      for (const std::string& k : known) all += (all.empty() ? "" : ", ") + k;
      return Status::InvalidArgument(name + ": not a parameter of this list (known: " + all + ")");
    }
  ListQuery q;
  LW_ASSIGN_OR_RETURN(q.limit, ParseLimit(req.get_param_value("limit")));
  LW_ASSIGN_OR_RETURN(q.order, ParseListOrder(req.get_param_value("order")));
  q.page_token = req.get_param_value("page_token");
  q.sort = req.get_param_value("sort");
  if (!q.sort.empty() && !columns.sortable.count(q.sort)) {
    std::string all;
    for (const auto& [name, expr] : columns.sortable) all += (all.empty() ? "" : ", ") + name;
    return Status::InvalidArgument("sort: " + q.sort + " is not a column (known: " + all + ")");
  }
  const std::string dir = req.get_param_value("dir");
  if (!dir.empty() && dir != "asc" && dir != "desc")
    return Status::InvalidArgument("dir: expected \"asc\" or \"desc\"");
  q.descending = dir == "desc";
  q.text = req.get_param_value("q");
  q.tag = req.get_param_value("tag");
  if (q.text.size() > 200) return Status::InvalidArgument("q: at most 200 characters");
  if (q.tag.size() > 32) return Status::InvalidArgument("tag: at most 32 characters");
  const std::string archived = req.get_param_value("archived");
  if (archived == "only")
    q.archived = ArchivedFilter::kOnly;
  else if (archived == "all")
    q.archived = ArchivedFilter::kAll;
  else if (!archived.empty() && archived != "hidden")
    return Status::InvalidArgument("archived: expected \"hidden\", \"only\" or \"all\"");
  for (const char* name : {"created_after", "created_before"})
    if (req.has_param(name)) {
      double t = 0.0;
      LW_ASSIGN_OR_RETURN(t, TimeParam(name, req.get_param_value(name)));
      (std::string(name) == "created_after" ? q.created_after : q.created_before) = t;
    }
  for (const auto& [name, column] : columns.filters)
    if (req.has_param(name.c_str())) q.equals[name] = req.get_param_value(name.c_str());
  return q;
}

}  // namespace lakewatch
