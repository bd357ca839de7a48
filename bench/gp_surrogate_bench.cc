// GP surrogate pieces at a late-episode sample count on the Ypacarai water cells:
// adding 4 samples incrementally against a full refactor (the baseline), and the
// posterior prediction; and one fleet step's GP work (4 new samples, then the posterior)
// at field scale, the Ypacarai outline rasterized at 250 m down to 31.25 m: the
// incremental posterior with the hyperparameters held, beside the full solve that every
// step did before it (the baseline, same run).
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>
#include <string>

#include "core/gp_surrogate.h"
#include "core/json_file.h"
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

// The posterior solved in full (what a step whose hyperparameters moved costs).
void BM_GpPredict(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Fixture f = Make(n);
  GpSurrogate gp(Fixed(), f.map.rows(), f.map.cols(), f.map.water_cells(), n);
  gp.AddSamples(f.samples);
  gp.SetHyperparameters(5.0, 0.05);
  for (auto _ : state) {
    gp.InvalidateFactor();
    gp.Predict();
    benchmark::DoNotOptimize(gp.stddev().data());
  }
}

// The Ypacarai outline rasterized at `cell_size_m` (its own 250 m grid left out).
GridMap Ypacarai(double cell_size_m) {
  nlohmann::json outline = ReadJsonFile(MapsDirectory() + "/ypacarai.geojson", "map").take();
  for (nlohmann::json& feature : outline["features"]) feature["properties"] = {{"name", "fine"}};
  return ParseGeoJsonMap(outline.dump(), "ypacarai-fine", "bench", cell_size_m).take();
}

// One fleet step's GP work at scale: 4 new samples on top of `samples`, then the posterior;
// `incremental`: the hyperparameters held (only the new columns solved), else solved in
// full. Arguments: cell size in cm, samples.
void BM_GpStepAtScale(benchmark::State& state, bool incremental) {
  const GridMap map = Ypacarai(static_cast<double>(state.range(0)) / 100.0);
  const int n = static_cast<int>(state.range(1));
  Rng rng(2);
  const auto& water = map.water_cells();
  const std::vector<int> perm = rng.Permutation(static_cast<int>(water.size()));
  std::vector<GpSample> base, last;
  for (int i = 0; i < n + 4; ++i) {
    const double sd = rng.Uniform(0.005, 0.1);
    (i < n ? base : last).push_back({water[perm[i]], rng.Uniform(), sd * sd});
  }
  GpSurrogate gp(Fixed(), map.rows(), map.cols(), water, n + 4);
  for (auto _ : state) {
    state.PauseTiming();
    gp.Reset();
    gp.SetHyperparameters(5.0, 0.05);
    gp.AddSamples(base);
    gp.Predict();  // the step before: the posterior of the first n
    state.ResumeTiming();
    gp.AddSamples(last);
    if (!incremental) gp.InvalidateFactor();
    gp.Predict();
    benchmark::DoNotOptimize(gp.stddev().data());
  }
  state.counters["water_cells"] = static_cast<double>(water.size());
}

BENCHMARK(BM_GpAdd4Incremental)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GpFullRefactor)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GpPredict)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
// 250 m: 849 water cells; 125 m: ~3 400; 62.5 m: 13 541; 31.25 m: ~54 000.
void AtScale(benchmark::internal::Benchmark* b) {
  b->Args({25000, 200})
      ->Args({12500, 200})
      ->Args({6250, 200})
      ->Args({6250, 2000})
      ->Args({3125, 2000})
      ->Unit(benchmark::kMillisecond)
      ->Iterations(5);
}
BENCHMARK_CAPTURE(BM_GpStepAtScale, incremental, true)->Apply(AtScale);
BENCHMARK_CAPTURE(BM_GpStepAtScale, full, false)->Apply(AtScale);

}  // namespace
}  // namespace lakewatch
