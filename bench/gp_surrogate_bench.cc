// GP surrogate pieces at a late-episode sample count on the Ypacarai water cells:
// adding 4 samples incrementally against a full refactor (the baseline), and the
// posterior prediction; and one fleet step's GP work (4 new samples, then the posterior)
// at field scale, the Ypacarai outline rasterized at 250 m down to 31.25 m: the
// incremental posterior with the hyperparameters held, beside the full solve that every
// step did before it (the baseline, same run), and the sparse backend.
#include <benchmark/benchmark.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/gp_surrogate.h"
#include "core/json_file.h"
#include "core/map_library.h"
#include "core/rng.h"
#include "core/sparse_gp.h"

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

// One fleet step's GP work at scale: 4 new samples on top of `samples`, then the posterior.
// kIncremental: the exact GP with the hyperparameters held (only the new columns solved);
// kFull: the exact GP solved in full (a step whose hyperparameters moved); kSparse: the
// sparse backend (400 inducing points) with the hyperparameters held (rank-1 updates);
// kSparseRebuild: the sparse backend rebuilt (its cost when they moved). Arguments: cell
// size in cm, samples. Counters: the backend's memory.
enum class StepMode { kIncremental, kFull, kSparse, kSparseRebuild };

void BM_GpStepAtScale(benchmark::State& state, StepMode mode) {
  const GridMap map = Ypacarai(static_cast<double>(state.range(0)) / 100.0);
  const int n = static_cast<int>(state.range(1));
  Rng rng(2);
  const auto& water = map.water_cells();
  if (n + 4 > static_cast<int>(water.size())) {
    state.SkipWithError("more samples than water cells (one sample per cell)");
    return;
  }
  const std::vector<int> perm = rng.Permutation(static_cast<int>(water.size()));
  std::vector<GpSample> base, last;
  for (int i = 0; i < n + 4; ++i) {
    const double sd = rng.Uniform(0.005, 0.1);
    (i < n ? base : last).push_back({water[perm[i]], rng.Uniform(), sd * sd});
  }
  const bool sparse = mode == StepMode::kSparse || mode == StepMode::kSparseRebuild;
  GpConfig config = Fixed();
  config.backend = sparse ? GpBackend::kSparse : GpBackend::kExact;
  std::unique_ptr<GpModel> gp = MakeGpModel(config, map.rows(), map.cols(), water, n + 4);
  for (auto _ : state) {
    state.PauseTiming();
    gp->Reset();
    gp->SetHyperparameters(5.0, 0.05);
    gp->AddSamples(base);
    gp->Predict();  // the step before: the posterior of the first n
    state.ResumeTiming();
    gp->AddSamples(last);
    if (mode == StepMode::kFull) static_cast<GpSurrogate&>(*gp).InvalidateFactor();
    if (mode == StepMode::kSparseRebuild) static_cast<SparseGp&>(*gp).Invalidate();
    gp->Predict();
    benchmark::DoNotOptimize(gp->stddev().data());
  }
  state.counters["water_cells"] = static_cast<double>(water.size());
  state.counters["memory_MB"] = static_cast<double>(gp->MemoryBytes()) / 1e6;
}

BENCHMARK(BM_GpAdd4Incremental)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GpFullRefactor)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GpPredict)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
// 250 m: 849 water cells; 125 m: ~3 400; 62.5 m: 13 541; 31.25 m: ~54 000. The exact GP
// up to 2 000 samples (8 000 at 54 000 cells would hold about 5 GB), the sparse one beyond.
void AtScale(benchmark::internal::Benchmark* b) {
  b->Args({25000, 200})
      ->Args({12500, 200})
      ->Args({12500, 2000})
      ->Args({6250, 200})
      ->Args({6250, 2000})
      ->Args({3125, 200})
      ->Args({3125, 2000})
      ->Unit(benchmark::kMillisecond)
      ->Iterations(5);
}
void AtScaleSparse(benchmark::internal::Benchmark* b) {
  AtScale(b);
  b->Args({6250, 8000})->Args({3125, 8000});
}
BENCHMARK_CAPTURE(BM_GpStepAtScale, incremental, StepMode::kIncremental)->Apply(AtScale);
BENCHMARK_CAPTURE(BM_GpStepAtScale, full, StepMode::kFull)->Apply(AtScale);
BENCHMARK_CAPTURE(BM_GpStepAtScale, sparse, StepMode::kSparse)->Apply(AtScaleSparse);
BENCHMARK_CAPTURE(BM_GpStepAtScale, sparse_rebuild, StepMode::kSparseRebuild)->Apply(AtScaleSparse);

}  // namespace
}  // namespace lakewatch
