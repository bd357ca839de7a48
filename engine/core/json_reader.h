// The one strict reader of JSON objects: every key must be claimed by a field ("$comment"
// excepted), and a type or range error names the key's full path ("fleet.budget: -1 is
// outside [0, 1e+06]"). Every config, spec and request reader uses it.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/cell.h"
#include "core/status.h"

namespace lakewatch {

// One table per enum, read and written through the same names.
template <typename E>
struct EnumName {
  E value;
  const char* name;
};

template <typename E, size_t N>
const char* NameOf(E value, const std::array<EnumName<E>, N>& names) {
  for (const EnumName<E>& n : names)
    if (n.value == value) return n.name;
  return "?";
}

template <typename E, size_t N>
std::optional<E> ValueOf(const std::string& name, const std::array<EnumName<E>, N>& names) {
  for (const EnumName<E>& n : names)
    if (name == n.name) return n.value;
  return std::nullopt;
}

// "a, b, c": the names in the table's order.
template <typename E, size_t N>
std::string Choices(const std::array<EnumName<E>, N>& names) {
  std::string all;
  for (const EnumName<E>& n : names) all += (all.empty() ? "" : ", ") + std::string(n.name);
  return all;
}

class JsonReader {
 public:
  // `object` must outlive the reader; `path` is its key path ("" at the top level).
  JsonReader(const nlohmann::json& object, std::string path)
      : object_(object), path_(std::move(path)) {}

  // "PATH: expected an object" unless it is one (call first).
  Status ExpectObject() const;
  std::string KeyPath(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  // The value of `key` (nullptr if absent), claimed.
  const nlohmann::json* Find(const std::string& key);

  // Each reads `key` into `out` if present (else leaves `out` as it is).
  Status Number(const std::string& key, double& out, double lo, double hi);
  // Compared as what it is before any narrowing (4294967299 is never read as 3).
  template <typename Int>
  Status Integer(const std::string& key, Int& out, int64_t lo, int64_t hi) {
    std::optional<int64_t> x;
    LW_RETURN_IF_ERROR(Integer64(key, x, lo, hi));
    if (x) out = static_cast<Int>(*x);
    return Status::Ok();
  }
  Status Bool(const std::string& key, bool& out);
  Status String(const std::string& key, std::string& out);
  Status Strings(const std::string& key, std::vector<std::string>& out);
  Status CellAt(const std::string& key, Cell& out);
  Status Object(const std::string& key, const nlohmann::json*& out);
  template <typename E, size_t N>
  Status Enum(const std::string& key, E& out, const std::array<EnumName<E>, N>& names) {
    const nlohmann::json* v = Find(key);
    if (!v) return Status::Ok();
    if (!v->is_string())
      return Status::InvalidArgument(KeyPath(key) + ": expected one of " + Choices(names));
    const std::optional<E> e = ValueOf(v->get<std::string>(), names);
    if (!e)
      return Status::InvalidArgument(KeyPath(key) + ": \"" + v->get<std::string>() +
                                     "\" is not one of " + Choices(names));
    out = *e;
    return Status::Ok();
  }

  // Call last: refuses the first key no field claimed.
  Status RejectUnknown() const;
  // For an object read by hand: claims `keys`, then refuses any other.
  Status OnlyKeys(std::initializer_list<const char*> keys);

 private:
  Status Integer64(const std::string& key, std::optional<int64_t>& out, int64_t lo, int64_t hi);

  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string> claimed_;
};

// "PATH: [row, col]" checks for a cell: two integers each in [-1e6, 1e6].
Status ReadCell(const nlohmann::json& v, const std::string& path, Cell& out);

}  // namespace lakewatch
