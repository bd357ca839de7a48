// Double DQN costs on one core, the built-in Ypacarai map: one batch-128 update
// (online forward/backward on o, online and target forward on o', Adam, Polyak)
// and batch-4 inference (one fleet decision), for both architectures; "paper" is
// the baseline measured in the same run.
#include <benchmark/benchmark.h>

#include "core/map_library.h"
#include "core/rng.h"
#include "rl/ddqn_learner.h"

namespace lakewatch {
namespace {

std::vector<Transition> RandomBatch(const GridMap& map, int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Transition> batch(n);
  for (Transition& t : batch) {
    for (CompactObservation* o : {&t.observation, &t.next_observation}) {
      for (size_t i = 0; i < map.water_cells().size(); ++i) {
        o->mean.push_back(static_cast<uint16_t>(rng.UniformInt(65536)));
        o->channel2.push_back(static_cast<uint16_t>(rng.UniformInt(65536)));
      }
      for (int k = 0; k < 4; ++k) {
        o->positions.push_back(map.water_cells()[rng.UniformInt(map.water_cells().size())]);
        o->knowledge.push_back(static_cast<float>(rng.Uniform(0.25, 1.0)));
      }
      o->sd = static_cast<float>(rng.Uniform(0.005, 0.5));
    }
    t.action = static_cast<int>(rng.UniformInt(8));
    t.reward = static_cast<float>(rng.Uniform());
  }
  return batch;
}

void BM_DdqnUpdate(benchmark::State& state, const char* architecture) {
  ConfigureTorchForCpu();
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  LearnerConfig config;
  config.network.architecture = architecture;
  std::unique_ptr<DdqnLearner> learner = DdqnLearner::Create(config, map).take();
  const std::vector<Transition> batch = RandomBatch(map, 128, 1);
  const std::vector<double> weights(128, 1.0);
  for (auto _ : state) benchmark::DoNotOptimize(learner->Update(batch, weights).loss);
  state.counters["parameters"] = static_cast<double>(learner->parameter_count());
}

void BM_DdqnInference(benchmark::State& state, const char* architecture) {
  ConfigureTorchForCpu();
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  LearnerConfig config;
  config.network.architecture = architecture;
  std::unique_ptr<DdqnLearner> learner = DdqnLearner::Create(config, map).take();
  const std::vector<Transition> batch = RandomBatch(map, 4, 2);
  std::vector<const CompactObservation*> obs;
  for (const Transition& t : batch) obs.push_back(&t.observation);
  for (auto _ : state) benchmark::DoNotOptimize(learner->Q(obs));
}

BENCHMARK_CAPTURE(BM_DdqnUpdate, egocentric, "egocentric")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnUpdate, compact, "compact")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnUpdate, paper, "paper")->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_DdqnInference, egocentric, "egocentric")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnInference, compact, "compact")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnInference, paper, "paper")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lakewatch
