#include "rl/actor_message.h"

#include <cmath>
#include <cstring>

#include "core/action.h"

namespace lakewatch {

namespace {

constexpr uint32_t kMagic = 0x4C574145;  // "LWAE"

template <typename T>
void Put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <typename T>
void PutVector(std::string& out, const std::vector<T>& v) {
  Put(out, static_cast<uint32_t>(v.size()));
  if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

struct Reader {
  const std::string& bytes;
  size_t at = 0;
  bool ok = true;
  template <typename T>
  T Get() {
    T v{};
    if (at + sizeof v > bytes.size()) {
      ok = false;
      return v;
    }
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  template <typename T>
  std::vector<T> GetVector(uint32_t max) {
    const uint32_t n = Get<uint32_t>();
    if (!ok || n > max || at + n * sizeof(T) > bytes.size()) {
      ok = false;
      return {};
    }
    std::vector<T> v(n);
    // An empty vector's data() may be null, which memcpy must not be given even for 0 bytes.
    if (n > 0) std::memcpy(v.data(), bytes.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    return v;
  }
};

void PutObservation(std::string& out, const CompactObservation& o) {
  PutVector(out, o.mean);
  PutVector(out, o.channel2);
  PutVector(out, o.view);
  std::vector<int16_t> cells;
  for (const Cell& c : o.positions) {
    cells.push_back(static_cast<int16_t>(c.row));
    cells.push_back(static_cast<int16_t>(c.col));
  }
  PutVector(out, cells);
  PutVector(out, o.knowledge);
  Put(out, o.sd);
  Put(out, o.budget_left);
}

CompactObservation GetObservation(Reader& in) {
  CompactObservation o;
  o.mean = in.GetVector<uint16_t>(1 << 20);
  o.channel2 = in.GetVector<uint16_t>(1 << 20);
  o.view = in.GetVector<uint8_t>(1 << 20);
  const std::vector<int16_t> cells = in.GetVector<int16_t>(512);
  if (cells.size() % 2 != 0) in.ok = false;  // a row and a column per vehicle
  for (size_t i = 0; i + 1 < cells.size(); i += 2) o.positions.push_back({cells[i], cells[i + 1]});
  o.knowledge = in.GetVector<float>(256);
  o.sd = in.Get<float>();
  o.budget_left = in.Get<float>();
  if (o.positions.size() != o.knowledge.size() || o.mean.size() != o.channel2.size()) in.ok = false;
  return o;
}

}  // namespace

std::string EncodeActorEpisode(const ActorEpisode& e) {
  std::string out;
  Put(out, kMagic);
  Put(out, static_cast<int32_t>(e.actor));
  Put(out, static_cast<int32_t>(e.episode));
  Put(out, e.episode_return);
  Put(out, static_cast<int32_t>(e.length));
  Put(out, static_cast<int32_t>(e.weights_version));
  Put(out, static_cast<uint32_t>(e.transitions.size()));
  for (size_t i = 0; i < e.transitions.size(); ++i) {
    const Transition& t = e.transitions[i];
    PutObservation(out, t.observation);
    PutObservation(out, t.next_observation);
    Put(out, static_cast<uint8_t>(t.action));
    Put(out, t.reward);
    Put(out, static_cast<uint8_t>(t.done));
    Put(out, i < e.td_errors.size() ? e.td_errors[i] : 0.0);
  }
  return out;
}

Result<ActorEpisode> DecodeActorEpisode(const std::string& bytes) {
  Reader in{bytes};
  if (in.Get<uint32_t>() != kMagic || !in.ok)
    return Status::InvalidArgument("actor message: bad magic");
  ActorEpisode e;
  e.actor = in.Get<int32_t>();
  e.episode = in.Get<int32_t>();
  e.episode_return = in.Get<double>();
  e.length = in.Get<int32_t>();
  e.weights_version = in.Get<int32_t>();
  const uint32_t n = in.Get<uint32_t>();
  if (!in.ok || n > 100000) return Status::InvalidArgument("actor message: bad transition count");
  for (uint32_t i = 0; i < n && in.ok; ++i) {
    Transition t;
    t.observation = GetObservation(in);
    t.next_observation = GetObservation(in);
    t.action = in.Get<uint8_t>();
    t.reward = in.Get<float>();
    const uint8_t done = in.Get<uint8_t>();
    t.done = done != 0;
    e.td_errors.push_back(in.Get<double>());
    // A TD error becomes the transition's priority in the learner's sum tree: one NaN there
    // would break sampling from the whole buffer.
    if (t.action < 0 || t.action >= kActionCount || done > 1 || !std::isfinite(t.reward) ||
        !std::isfinite(e.td_errors.back()))
      in.ok = false;
    e.transitions.push_back(std::move(t));
  }
  if (!in.ok) return Status::InvalidArgument("actor message: truncated or malformed");
  if (in.at != bytes.size()) return Status::InvalidArgument("actor message: trailing bytes");
  return e;
}

}  // namespace lakewatch
