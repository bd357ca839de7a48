// One whole 4-agent fleet step (move, sample, GP fit + predict, reward,
// metrics) over random-walk episodes on the built-in Ypacarai map, reference GP
// fit. The reference Python takes about 14 ms per step on one core (docs/implementation-notes.md
// §15).
#include <benchmark/benchmark.h>

#include "core/map_library.h"
#include "planners/random_walker.h"

namespace lakewatch {
namespace {

void FleetStep(benchmark::State& state, HyperparameterFit fit) {
  Result<GridMap> map = LoadBuiltinMap("ypacarai");
  if (!map.ok()) {
    state.SkipWithError(map.message().c_str());
    return;
  }
  EnvironmentConfig config;
  config.gp.fit = fit;
  Result<Scenario> scenario = Scenario::Create(config, map.take());
  Episode episode(scenario.value(), 0);
  RandomWalker walker;
  walker.Reset(episode);
  uint64_t next_episode = 1;
  int64_t steps = 0;
  for (auto _ : state) {
    if (episode.done()) {
      state.PauseTiming();
      episode.Reset(next_episode++);
      walker.Reset(episode);
      state.ResumeTiming();
    }
    episode.Step(walker.Act(episode));
    ++steps;
  }
  state.counters["episodes"] = static_cast<double>(next_episode);
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}

void BM_FleetStepReferenceFit(benchmark::State& state) {
  FleetStep(state, HyperparameterFit::kReference);
}
void BM_FleetStepFixedHyperparameters(benchmark::State& state) {
  FleetStep(state, HyperparameterFit::kFixed);
}
BENCHMARK(BM_FleetStepReferenceFit)->Unit(benchmark::kMicrosecond)->MinTime(3.0);
// Baseline in the same run: the same step without the hyperparameter fit.
BENCHMARK(BM_FleetStepFixedHyperparameters)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

}  // namespace
}  // namespace lakewatch
