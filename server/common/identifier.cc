#include "common/identifier.h"

#include <mutex>
#include <random>

namespace lakewatch {

std::string NewId(char prefix) {
  static std::mutex mutex;
  static std::mt19937_64 engine{std::random_device{}()};
  uint64_t v;
  {
    std::lock_guard<std::mutex> lock(mutex);
    v = engine();
  }
  static const char* hex = "0123456789abcdef";
  std::string id = {prefix, '-'};
  for (int i = 15; i >= 0; --i) id.push_back(hex[(v >> (4 * i)) & 0xF]);
  return id;
}

bool IsValidId(const std::string& id, char prefix) {
  if (id.size() != 18 || id[0] != prefix || id[1] != '-') return false;
  for (size_t i = 2; i < id.size(); ++i)
    if (!((id[i] >= '0' && id[i] <= '9') || (id[i] >= 'a' && id[i] <= 'f'))) return false;
  return true;
}

std::string PageToken(int64_t seq) { return "p" + std::to_string(seq); }

Result<int64_t> ParsePageToken(const std::string& token) {
  if (token.empty()) return int64_t{0};
  const bool digits = token.size() >= 2 && token.size() <= 19 && token[0] == 'p' &&
                      token.find_first_not_of("0123456789", 1) == std::string::npos;
  if (!digits) return Status::InvalidArgument("page_token: not a token this server made");
  return static_cast<int64_t>(std::stoll(token.substr(1)));
}

Result<ListOrder> ParseListOrder(const std::string& text) {
  if (text.empty() || text == "oldest") return ListOrder::kOldestFirst;
  if (text == "newest") return ListOrder::kNewestFirst;
  return Status::InvalidArgument("order: expected \"oldest\" or \"newest\"");
}

Result<int> ParseLimit(const std::string& text) {
  if (text.empty()) return 20;
  if (text.size() > 3 || text.find_first_not_of("0123456789") != std::string::npos)
    return Status::InvalidArgument("limit: expected an integer in [1, 100]");
  const int n = std::stoi(text);
  if (n < 1 || n > 100) return Status::InvalidArgument("limit: expected an integer in [1, 100]");
  return n;
}

}  // namespace lakewatch
