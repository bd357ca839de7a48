// GP surrogate pieces at a late-episode sample count on the Ypacarai water cells:
// adding 4 samples incrementally against a full refactor (the baseline), and the
// posterior prediction.
#include <benchmark/benchmark.h>

#include "core/gp_surrogate.h"
#include "core/map_library.h"
#include "core/rng.h"

namespace lakewatch {
namespace {

struct Fixture {
  GridMap map;
  std::vector<GpSample> samples;
};

Fixture Make(int n) {
  Fixture f{LoadBuiltinMap("ypacarai").take(), {}};
  Rng rng(1);
  const auto& water = f.map.water_cells();
  std::vector<int> perm = rng.Permutation(static_cast<int>(water.size()));
  for (int i = 0; i < n; ++i) {
    const double sd = rng.Uniform(0.005, 0.5);
    f.samples.push_back({water[perm[i]], rng.Uniform(), sd * sd});
  }
  return f;
}

GpConfig Fixed() {
  GpConfig c;
  c.fit = HyperparameterFit::kFixed;
  return c;
}

void BM_GpAdd4Incremental(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Fixture f = Make(n + 4);
  GpSurrogate gp(Fixed(), f.map.rows(), f.map.cols(), f.map.water_cells(), n + 4);
  const std::vector<GpSample> base(f.samples.begin(), f.samples.begin() + n);
  const std::vector<GpSample> last(f.samples.begin() + n, f.samples.end());
  for (auto _ : state) {
    state.PauseTiming();
    gp.Reset();
    gp.AddSamples(base);
    gp.Evaluate(5.0, 0.05);  // factor of the first n
    state.ResumeTiming();
    gp.AddSamples(last);
    benchmark::DoNotOptimize(gp.Evaluate(5.0, 0.05));
  }
}

void BM_GpFullRefactor(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Fixture f = Make(n + 4);
  GpSurrogate gp(Fixed(), f.map.rows(), f.map.cols(), f.map.water_cells(), n + 4);
  gp.AddSamples(f.samples);
  for (auto _ : state) {
    gp.InvalidateFactor();
    benchmark::DoNotOptimize(gp.Evaluate(5.0, 0.05));
  }
}

void BM_GpPredict(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Fixture f = Make(n);
  GpSurrogate gp(Fixed(), f.map.rows(), f.map.cols(), f.map.water_cells(), n);
  gp.AddSamples(f.samples);
  gp.SetHyperparameters(5.0, 0.05);
  for (auto _ : state) {
    gp.Predict();
    benchmark::DoNotOptimize(gp.stddev().data());
  }
}

BENCHMARK(BM_GpAdd4Incremental)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GpFullRefactor)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GpPredict)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace lakewatch
