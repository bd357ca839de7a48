#include "core/json_reader.h"

#include <cmath>
#include <sstream>

#include "core/json_file.h"

namespace lakewatch {

using nlohmann::json;

namespace {

template <typename T>
std::string Outside(const std::string& where, T x, T lo, T hi) {
  std::ostringstream msg;
  msg << where << ": " << x << " is outside [" << lo << ", " << hi << "]";
  return msg.str();
}

}  // namespace

Status JsonReader::ExpectObject() const {
  if (object_.is_object()) return Status::Ok();
  return Status::InvalidArgument((path_.empty() ? std::string("the document") : path_) +
                                 ": expected an object");
}

const json* JsonReader::Find(const std::string& key) {
  claimed_.insert(key);
  if (!object_.is_object()) return nullptr;
  auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

Status JsonReader::Number(const std::string& key, double& out, double lo, double hi) {
  const json* v = Find(key);
  if (!v) return Status::Ok();
  if (!v->is_number()) return Status::InvalidArgument(KeyPath(key) + ": expected a number");
  const double x = v->get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    return Status::InvalidArgument(Outside(KeyPath(key), x, lo, hi));
  out = x;
  return Status::Ok();
}

Status JsonReader::Integer64(const std::string& key, std::optional<int64_t>& out, int64_t lo,
                             int64_t hi) {
  const json* v = Find(key);
  if (!v) return Status::Ok();
  if (!v->is_number_integer())
    return Status::InvalidArgument(KeyPath(key) + ": expected an integer");
  if (v->is_number_unsigned() && v->get<uint64_t>() > static_cast<uint64_t>(hi)) {
    std::ostringstream msg;
    msg << KeyPath(key) << ": " << v->get<uint64_t>() << " is outside [" << lo << ", " << hi << "]";
    return Status::InvalidArgument(msg.str());
  }
  const int64_t x = v->get<int64_t>();
  if (x < lo || x > hi) return Status::InvalidArgument(Outside(KeyPath(key), x, lo, hi));
  out = x;
  return Status::Ok();
}

Status JsonReader::Bool(const std::string& key, bool& out) {
  const json* v = Find(key);
  if (!v) return Status::Ok();
  if (!v->is_boolean()) return Status::InvalidArgument(KeyPath(key) + ": expected true or false");
  out = v->get<bool>();
  return Status::Ok();
}

Status JsonReader::String(const std::string& key, std::string& out) {
  const json* v = Find(key);
  if (!v) return Status::Ok();
  if (!v->is_string()) return Status::InvalidArgument(KeyPath(key) + ": expected a string");
  out = v->get<std::string>();
  return Status::Ok();
}

Status JsonReader::Strings(const std::string& key, std::vector<std::string>& out) {
  const json* v = Find(key);
  if (!v) return Status::Ok();
  if (!v->is_array()) return Status::InvalidArgument(KeyPath(key) + ": expected a list of strings");
  std::vector<std::string> all;
  for (const json& s : *v) {
    if (!s.is_string())
      return Status::InvalidArgument(KeyPath(key) + ": expected a list of strings");
    all.push_back(s.get<std::string>());
  }
  out = std::move(all);
  return Status::Ok();
}

Status JsonReader::CellAt(const std::string& key, Cell& out) {
  const json* v = Find(key);
  if (!v) return Status::Ok();
  return ReadCell(*v, KeyPath(key), out);
}

Status JsonReader::Object(const std::string& key, const json*& out) {
  out = Find(key);
  if (out && !out->is_object())
    return Status::InvalidArgument(KeyPath(key) + ": expected an object");
  return Status::Ok();
}

Status JsonReader::RejectUnknown() const {
  if (!object_.is_object()) return Status::Ok();
  for (auto it = object_.begin(); it != object_.end(); ++it)
    if (it.key() != "$comment" && !claimed_.count(it.key()))
      return Status::InvalidArgument(KeyPath(it.key()) + ": unknown key");
  return Status::Ok();
}

Status JsonReader::OnlyKeys(std::initializer_list<const char*> keys) {
  for (const char* key : keys) claimed_.insert(key);
  return RejectUnknown();
}

Status ReadCell(const json& v, const std::string& path, Cell& out) {
  const std::optional<Cell> cell = JsonCell(v);
  if (!cell) return Status::InvalidArgument(path + ": expected a cell [row, col] of two integers");
  out = *cell;
  return Status::Ok();
}

}  // namespace lakewatch
