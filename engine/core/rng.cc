#include "core/rng.h"

#include <cmath>
#include <cstring>

#include "core/status.h"

namespace lakewatch {

namespace {
uint64_t SplitMix64(uint64_t& x) {
  uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(uint64_t seed) {
  uint64_t x = seed;
  for (uint64_t& s : s_) s = SplitMix64(x);
}

Rng Rng::ForStream(uint64_t seed, uint64_t episode, Stream concern, uint64_t sub) {
  // Mix the four coordinates through splitmix so nearby seeds give unrelated streams.
  uint64_t x = seed;
  uint64_t h = SplitMix64(x);
  x = h ^ (episode * 0xD6E8FEB86659FD93ULL);
  h = SplitMix64(x);
  x = h ^ (static_cast<uint64_t>(concern) * 0xA0761D6478BD642FULL);
  h = SplitMix64(x);
  x = h ^ (sub * 0xE7037ED1A0B428DBULL);
  return Rng(SplitMix64(x));
}

uint64_t Rng::NextU64() {
  const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

double Rng::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

uint64_t Rng::UniformInt(uint64_t n) {
  LW_CHECK(n > 0);
  // Rejection of the top partial block keeps x % n exactly uniform.
  const uint64_t limit = UINT64_MAX - (UINT64_MAX % n + 1) % n;
  uint64_t x = NextU64();
  while (x > limit) x = NextU64();
  return x % n;
}

double Rng::Normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  double u, v, s;
  do {
    u = 2.0 * Uniform() - 1.0;
    v = 2.0 * Uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_normal_ = v * f;
  has_spare_normal_ = true;
  return u * f;
}

std::vector<uint64_t> Rng::State() const {
  uint64_t spare;
  std::memcpy(&spare, &spare_normal_, sizeof spare);
  return {s_[0], s_[1], s_[2], s_[3], has_spare_normal_ ? 1u : 0u, spare};
}

void Rng::Restore(const std::vector<uint64_t>& state) {
  LW_CHECK(state.size() == 6);
  for (int i = 0; i < 4; ++i) s_[i] = state[i];
  has_spare_normal_ = state[4] != 0;
  std::memcpy(&spare_normal_, &state[5], sizeof spare_normal_);
}

std::vector<int> Rng::Permutation(int n) {
  std::vector<int> p(n);
  for (int i = 0; i < n; ++i) p[i] = i;
  for (int i = n - 1; i > 0; --i) {
    const int j = static_cast<int>(UniformInt(static_cast<uint64_t>(i) + 1));
    std::swap(p[i], p[j]);
  }
  return p;
}

}  // namespace lakewatch
