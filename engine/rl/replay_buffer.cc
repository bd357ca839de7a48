#include "rl/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/foveated_view.h"
#include "core/status.h"

namespace lakewatch {

SumMinTree::SumMinTree(int capacity) {
  leaves_ = 1;
  while (leaves_ < capacity) leaves_ *= 2;
  sum_.assign(2 * leaves_, 0.0);
  min_.assign(2 * leaves_, std::numeric_limits<double>::infinity());
}

void SumMinTree::Set(int i, double value) {
  int node = leaves_ + i;
  sum_[node] = value;
  min_[node] = value;
  for (node /= 2; node >= 1; node /= 2) {
    sum_[node] = sum_[2 * node] + sum_[2 * node + 1];
    min_[node] = std::min(min_[2 * node], min_[2 * node + 1]);
  }
}

int SumMinTree::Find(double mass) const {
  int node = 1;
  while (node < leaves_) {
    if (mass < sum_[2 * node]) {
      node = 2 * node;
    } else {
      mass -= sum_[2 * node];
      node = 2 * node + 1;
    }
  }
  return node - leaves_;
}

namespace {
uint16_t Quantize(float x) {
  const double v = std::clamp(static_cast<double>(x), 0.0, 1.0);
  return static_cast<uint16_t>(std::floor(v * 65535.0));
}
float Dequantize(uint16_t q) { return static_cast<float>(q / 65535.0); }
}  // namespace

CompactObservation Compress(const GridMap& map, const Observation& o) {
  CompactObservation c;
  const int hw = map.size();
  const std::vector<int>& water = map.water_indices();
  c.mean.reserve(water.size());
  c.channel2.reserve(water.size());
  for (int i : water) {
    c.mean.push_back(Quantize(o.data[hw + i]));
    c.channel2.push_back(Quantize(o.data[2 * hw + i]));
  }
  for (int i = 0; i < hw; ++i)
    if (o.data[3 * hw + i] != 0.0f)
      c.positions.push_back(map.cell(i)), c.knowledge.push_back(o.data[3 * hw + i]);
  for (int i = 0; i < hw; ++i)
    if (o.data[4 * hw + i] != 0.0f)
      c.positions.push_back(map.cell(i)), c.knowledge.push_back(o.data[4 * hw + i]);
  c.sd = static_cast<float>(o.sd);
  c.budget_left = static_cast<float>(o.budget_left);
  return c;
}

void Decompress(const GridMap& map, const CompactObservation& c, float* out) {
  const int hw = map.size();
  std::fill(out, out + 5 * hw, 0.0f);
  const std::vector<int>& water = map.water_indices();
  for (size_t k = 0; k < water.size(); ++k) {
    const int i = water[k];
    out[i] = 1.0f;
    out[hw + i] = Dequantize(c.mean[k]);
    out[2 * hw + i] = Dequantize(c.channel2[k]);
  }
  for (size_t j = 0; j < c.positions.size(); ++j)
    out[(j == 0 ? 3 : 4) * hw + map.index(c.positions[j])] = c.knowledge[j];
}

CompactObservation CompressFoveated(const Observation& o) {
  const int size = FoveatedSize(o.channels);
  std::vector<float> view(size);
  BuildFoveatedView(o, view.data());
  CompactObservation c;
  c.view.resize(size);
  for (int k = 0; k < size; ++k)
    c.view[k] = static_cast<uint8_t>(std::lround(std::clamp(view[k], 0.0f, 1.0f) * 255.0f));
  c.sd = static_cast<float>(o.sd);
  c.budget_left = static_cast<float>(o.budget_left);
  return c;
}

void DecompressFoveated(const CompactObservation& c, float* out) {
  for (size_t k = 0; k < c.view.size(); ++k) out[k] = c.view[k] * (1.0f / 255.0f);
}

ReplayBuffer::ReplayBuffer(const ReplayConfig& config, int water_cells, int max_agents)
    : config_(config), water_(water_cells), agents_(max_agents), tree_(config.capacity) {
  LW_CHECK(config_.capacity > 0 && water_ >= 0 && agents_ >= 0 && agents_ < 256);
}

ReplayBuffer ReplayBuffer::ForFoveatedViews(const ReplayConfig& config, int observation_channels) {
  ReplayBuffer buffer(config, 0, 0);
  buffer.view_ = FoveatedSize(observation_channels);
  return buffer;
}

double ReplayBuffer::BytesPerFoveatedTransition(int observation_channels) {
  return 2.0 * FoveatedSize(observation_channels) + 2 + 4 * sizeof(float) + 2 +
         2 * 2 * sizeof(double);
}

void ReplayBuffer::Grow(int slots) {
  // Storage grows with the buffer (doubling, up to the capacity), so a 1e6-transition
  // buffer costs memory only as it fills.
  if (slots <= allocated_) return;
  allocated_ = std::min(config_.capacity, std::max(slots, 2 * allocated_ + 1024));
  const size_t n = static_cast<size_t>(allocated_);
  maps_.resize(n * 2 * 2 * water_, 0);
  views_.resize(n * 2 * view_, 0);
  cells_.resize(n * 2 * agents_ * 2, 0);
  knowledge_.resize(n * 2 * agents_, 0.0f);
  counts_.resize(n * 2, 0);
  sd_.resize(n, 0.0f);
  budget_left_.resize(n * 2, 1.0f);
  reward_.resize(n, 0.0f);
  action_.resize(n, 0);
  done_.resize(n, 0);
}

double ReplayBuffer::BytesPerTransition(int water_cells, int max_agents) {
  const double observation =
      2.0 * water_cells * sizeof(uint16_t) + max_agents * (2 * sizeof(int16_t) + sizeof(float)) + 1;
  return 2 * observation + 4 * sizeof(float) + 2 + 2 * 2 * sizeof(double);
}

void ReplayBuffer::Store(int slot, int which, const CompactObservation& o) {
  budget_left_[static_cast<size_t>(slot) * 2 + which] = o.budget_left;
  if (view_ > 0) {
    LW_CHECK(static_cast<int>(o.view.size()) == view_);
    std::copy(o.view.begin(), o.view.end(),
              &views_[(static_cast<size_t>(slot) * 2 + which) * view_]);
    return;
  }
  LW_CHECK(static_cast<int>(o.mean.size()) == water_ &&
           static_cast<int>(o.channel2.size()) == water_ &&
           static_cast<int>(o.positions.size()) <= agents_);
  uint16_t* maps = &maps_[(static_cast<size_t>(slot) * 2 + which) * 2 * water_];
  std::copy(o.mean.begin(), o.mean.end(), maps);
  std::copy(o.channel2.begin(), o.channel2.end(), maps + water_);
  const size_t f = static_cast<size_t>(slot) * 2 + which;
  counts_[f] = static_cast<uint8_t>(o.positions.size());
  for (size_t j = 0; j < o.positions.size(); ++j) {
    cells_[(f * agents_ + j) * 2] = static_cast<int16_t>(o.positions[j].row);
    cells_[(f * agents_ + j) * 2 + 1] = static_cast<int16_t>(o.positions[j].col);
    knowledge_[f * agents_ + j] = o.knowledge[j];
  }
}

CompactObservation ReplayBuffer::Load(int slot, int which) const {
  CompactObservation o;
  if (view_ > 0) {
    const uint8_t* v = &views_[(static_cast<size_t>(slot) * 2 + which) * view_];
    o.view.assign(v, v + view_);
    o.sd = sd_[slot];
    o.budget_left = budget_left_[static_cast<size_t>(slot) * 2 + which];
    return o;
  }
  const uint16_t* maps = &maps_[(static_cast<size_t>(slot) * 2 + which) * 2 * water_];
  o.mean.assign(maps, maps + water_);
  o.channel2.assign(maps + water_, maps + 2 * water_);
  const size_t f = static_cast<size_t>(slot) * 2 + which;
  for (int j = 0; j < counts_[f]; ++j) {
    o.positions.push_back({cells_[(f * agents_ + j) * 2], cells_[(f * agents_ + j) * 2 + 1]});
    o.knowledge.push_back(knowledge_[f * agents_ + j]);
  }
  o.sd = sd_[slot];
  o.budget_left = budget_left_[static_cast<size_t>(slot) * 2 + which];
  return o;
}

void ReplayBuffer::Add(const Transition& t) {
  Grow(next_ + 1);
  Store(next_, 0, t.observation);
  Store(next_, 1, t.next_observation);
  sd_[next_] = t.observation.sd;
  reward_[next_] = t.reward;
  action_[next_] = static_cast<uint8_t>(t.action);
  done_[next_] = t.done;
  tree_.Set(next_, std::pow(max_priority_, config_.alpha));
  next_ = (next_ + 1) % config_.capacity;
  size_ = std::min(size_ + 1, config_.capacity);
}

void ReplayBuffer::Add(const Transition& t, double td_error) {
  const int slot = next_;
  Add(t);
  UpdatePriorities({slot}, {td_error});
}

Transition ReplayBuffer::at(int i) const {
  Transition t;
  t.observation = Load(i, 0);
  t.next_observation = Load(i, 1);
  t.action = action_[i];
  t.reward = reward_[i];
  t.done = done_[i] != 0;
  return t;
}

SampledBatch ReplayBuffer::Sample(int batch, double beta, Rng& rng) const {
  LW_CHECK(size_ > 0 && batch > 0);
  SampledBatch out;
  const double total = tree_.Total();
  const double segment = total / batch;
  // The largest weight comes from the smallest probability.
  const double p_min = tree_.Min() / total;
  const double max_weight = std::pow(p_min * size_, -beta);
  for (int k = 0; k < batch; ++k) {
    const double mass = std::min(segment * (k + rng.Uniform()), std::nextafter(total, 0.0));
    const int i = std::min(tree_.Find(mass), size_ - 1);
    const double p = tree_.Get(i) / total;
    out.indices.push_back(i);
    out.weights.push_back(std::pow(p * size_, -beta) / max_weight);
  }
  return out;
}

void ReplayBuffer::UpdatePriorities(const std::vector<int>& indices,
                                    const std::vector<double>& td_errors) {
  LW_CHECK(indices.size() == td_errors.size());
  for (size_t k = 0; k < indices.size(); ++k) {
    const double d = td_errors[k];
    const double p =
        (config_.priority == PriorityForm::kSquaredError ? d * d : std::abs(d)) + config_.epsilon;
    max_priority_ = std::max(max_priority_, p);
    tree_.Set(indices[k], std::pow(p, config_.alpha));
  }
}

namespace {
template <typename T>
void Put(std::string& out, const std::vector<T>& v) {
  const uint64_t n = v.size();
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  if (n > 0) out.append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
}
template <typename T>
bool Take(const std::string& in, size_t& pos, std::vector<T>& v) {
  uint64_t n = 0;
  if (pos + sizeof n > in.size()) return false;
  std::memcpy(&n, in.data() + pos, sizeof n);
  pos += sizeof n;
  if (n != v.size() || pos + n * sizeof(T) > in.size()) return false;
  // An empty vector's data() may be null, which memcpy must not be given even for 0 bytes.
  if (n > 0) std::memcpy(v.data(), in.data() + pos, n * sizeof(T));
  pos += n * sizeof(T);
  return true;
}
}  // namespace

std::string ReplayBuffer::Serialize() const {
  // Only the filled slots: [0, size) (the ring's order is kept by next_).
  const size_t n = static_cast<size_t>(size_);
  auto head = [n](const auto& v, size_t per) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    return std::vector<T>(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n * per));
  };
  std::string out;
  std::vector<double> priorities(n);
  for (size_t i = 0; i < n; ++i) priorities[i] = tree_.Get(static_cast<int>(i));
  Put(out, std::vector<int64_t>{config_.capacity, water_, agents_, next_, size_, view_});
  Put(out, std::vector<double>{max_priority_});
  Put(out, head(maps_, 2 * 2 * water_));
  Put(out, head(views_, 2 * view_));
  Put(out, head(cells_, 2 * agents_ * 2));
  Put(out, head(knowledge_, 2 * agents_));
  Put(out, head(counts_, 2));
  Put(out, head(sd_, 1));
  Put(out, head(budget_left_, 2));
  Put(out, head(reward_, 1));
  Put(out, head(action_, 1));
  Put(out, head(done_, 1));
  Put(out, priorities);
  return out;
}

Status ReplayBuffer::Deserialize(const std::string& blob) {
  size_t pos = 0;
  std::vector<int64_t> header(6);
  if (!Take(blob, pos, header) || header[0] != config_.capacity || header[1] != water_ ||
      header[2] != agents_ || header[3] < 0 || header[3] >= config_.capacity || header[4] < 0 ||
      header[4] > config_.capacity || header[5] != view_ ||
      (header[4] < header[0] && header[3] != header[4]))  // not full: the next slot is the size
    return Status::InvalidArgument("replay buffer: the checkpoint's shapes differ from this run's");
  const int size = static_cast<int>(header[4]);
  Grow(size);
  const size_t n = static_cast<size_t>(size);
  auto take_head = [&](auto& v, size_t per) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    std::vector<T> part(n * per);
    if (!Take(blob, pos, part)) return false;
    std::copy(part.begin(), part.end(), v.begin());
    return true;
  };
  std::vector<double> max_priority(1), priorities(n);
  if (!Take(blob, pos, max_priority) || !take_head(maps_, 2 * 2 * water_) ||
      !take_head(views_, 2 * view_) || !take_head(cells_, 2 * agents_ * 2) ||
      !take_head(knowledge_, 2 * agents_) || !take_head(counts_, 2) || !take_head(sd_, 1) ||
      !take_head(budget_left_, 2) || !take_head(reward_, 1) || !take_head(action_, 1) ||
      !take_head(done_, 1) || !Take(blob, pos, priorities))
    return Status::InvalidArgument("replay buffer: truncated or damaged checkpoint");
  if (pos != blob.size())
    return Status::InvalidArgument("replay buffer: bytes after the end of the checkpoint");
  // The sampling tree sums priorities: each one finite and non-negative, the largest positive.
  if (!std::isfinite(max_priority[0]) || max_priority[0] <= 0.0 ||
      !std::all_of(priorities.begin(), priorities.end(),
                   [](double p) { return std::isfinite(p) && p >= 0.0; }))
    return Status::InvalidArgument("replay buffer: a damaged priority in the checkpoint");
  next_ = static_cast<int>(header[3]);
  size_ = size;
  max_priority_ = max_priority[0];
  for (int i = 0; i < size; ++i) tree_.Set(i, priorities[i]);
  return Status::Ok();
}

}  // namespace lakewatch
