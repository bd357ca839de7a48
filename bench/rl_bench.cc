// Double DQN costs on one core, the built-in Ypacarai map: one batch-128 update
// (online forward/backward on o, online and target forward on o', Adam, Polyak)
// and batch-4 inference (one fleet decision), for every architecture ("foveated-sigma" reads
// 30 planes instead of 25); "paper" and
// "egocentric" are the baselines measured in the same run. BM_DdqnDecision adds the
// encoding of real observations (the foveated view's pooling, the map-fixed compression);
// BM_TrainingEpisode is whole training episodes (play, store, one update per 4 fleet
// steps) of the single-process trainer, as episodes per hour.
#include <benchmark/benchmark.h>

#include "core/episode.h"
#include "core/foveated_view.h"
#include "core/json_file.h"
#include "core/keep_freed_memory.h"
#include "core/map_library.h"
#include "core/rng.h"
#include "rl/ddqn_learner.h"
#include "rl/ddqn_planner.h"
#include "rl/ddqn_trainer.h"
#include "rl/training_json.h"

namespace lakewatch {
namespace {

// `observation_channels`: 6 for the foveated-sigma network's views, else 5.
std::vector<Transition> RandomBatch(const GridMap& map, int n, uint64_t seed,
                                    int observation_channels) {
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
      for (int k = 0; k < FoveatedSize(observation_channels); ++k)
        o->view.push_back(static_cast<uint8_t>(rng.UniformInt(256)));
      o->sd = static_cast<float>(rng.Uniform(0.005, 0.5));
    }
    t.action = static_cast<int>(rng.UniformInt(8));
    t.reward = static_cast<float>(rng.Uniform());
  }
  return batch;
}

// A freshly initialised network of `architecture` for the Ypacarai map, torch set up for
// `threads` intra-op threads (one core unless said).
std::unique_ptr<DdqnLearner> FreshLearner(const char* architecture, const GridMap& map,
                                          int threads = 1) {
  ConfigureTorchForCpu(threads);
  LearnerConfig config;
  config.network.architecture = architecture;
  return DdqnLearner::Create(config, map).take();
}

// `threads` > 1: what both cores would buy the single-process learner (the update is most
// of a training episode's time), beside the one-thread row of the same run.
void BM_DdqnUpdate(benchmark::State& state, const char* architecture, int threads) {
  const KeepFreedMemory keep_freed_memory;  // as training runs
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  std::unique_ptr<DdqnLearner> learner = FreshLearner(architecture, map, threads);
  const std::vector<Transition> batch =
      RandomBatch(map, 128, 1, learner->config().network.observation_channels());
  const std::vector<double> weights(128, 1.0);
  for (auto _ : state) benchmark::DoNotOptimize(learner->Update(batch, weights).loss);
  state.counters["parameters"] = static_cast<double>(learner->parameter_count());
  ConfigureTorchForCpu();
}

void BM_DdqnInference(benchmark::State& state, const char* architecture) {
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  std::unique_ptr<DdqnLearner> learner = FreshLearner(architecture, map);
  const std::vector<Transition> batch =
      RandomBatch(map, 4, 2, learner->config().network.observation_channels());
  std::vector<const CompactObservation*> obs;
  for (const Transition& t : batch) obs.push_back(&t.observation);
  for (auto _ : state) benchmark::DoNotOptimize(learner->Q(obs));
}

// The four agents' observations at the start of episode 0 on `map` (default config), with
// the uncertainty plane where the network reads it.
std::vector<Observation> StartingObservations(const GridMap& map, bool with_uncertainty = false) {
  EnvironmentConfig env;
  const Scenario scenario = Scenario::Create(env, map).take();
  Episode episode(scenario, 0);
  std::vector<Observation> obs(4);
  for (int i = 0; i < 4; ++i) episode.Observe(i, obs[i], env.observation.channel, with_uncertainty);
  return obs;
}

std::vector<const Observation*> Pointers(const std::vector<Observation>& obs) {
  std::vector<const Observation*> ptrs;
  for (const Observation& o : obs) ptrs.push_back(&o);
  return ptrs;
}

// One fleet decision from the episode's own observations: encode 4 observations, Q values.
void BM_DdqnDecision(benchmark::State& state, const char* architecture) {
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  std::unique_ptr<DdqnLearner> learner = FreshLearner(architecture, map);
  const std::vector<Observation> obs =
      StartingObservations(map, learner->config().network.reads_uncertainty());
  const std::vector<const Observation*> ptrs = Pointers(obs);
  for (auto _ : state) benchmark::DoNotOptimize(learner->Q(ptrs));
}

// The same decision through k views of the grid (ViewAveragedQ): k observations per agent
// transformed, one batch of 4 k, the values mapped back and averaged.
void BM_DdqnDecisionViews(benchmark::State& state) {
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  std::unique_ptr<DdqnLearner> learner = FreshLearner("foveated", map);
  const std::vector<Observation> obs = StartingObservations(map);
  const std::vector<const Observation*> ptrs = Pointers(obs);
  const int views = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(ViewAveragedQ(*learner, ptrs, views));
}

// Training episodes after a warm-up that fills the replay: episodes per hour, torch on
// `threads` intra-op threads (the environment's work is single-threaded either way);
// `architecture`, if given, replaces the config's network.
void BM_TrainingEpisode(benchmark::State& state, const char* config_file, int threads,
                        const char* architecture = nullptr) {
  ConfigureTorchForCpu(threads);
  const KeepFreedMemory keep_freed_memory;  // as training runs
  TrainingConfig config;
  config.environment.fleet.random_sds = true;
  const Result<nlohmann::json> json =
      ReadJsonFile(std::string(LAKEWATCH_SOURCE_DIR) + "/configs/train/" + config_file, "config");
  LW_CHECK(json.ok() && ApplyTrainingJson(json.value(), config).ok());
  if (architecture) config.learner.network.architecture = architecture;
  config.learning_starts = 5;
  config.replay.capacity = 20000;
  config.eval_every = 0;
  std::unique_ptr<DdqnTrainer> trainer =
      DdqnTrainer::Create(config, LoadBuiltinMap(config.environment.map).take()).take();
  for (int k = 0; k < 10; ++k) trainer->RunEpisode();
  int episodes = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(trainer->RunEpisode().loss);
    ++episodes;
  }
  state.counters["episodes_per_hour"] =
      benchmark::Counter(3600.0 * episodes, benchmark::Counter::kIsRate);
  ConfigureTorchForCpu();
}

BENCHMARK_CAPTURE(BM_DdqnUpdate, foveated, "foveated", 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnUpdate, foveated_2threads, "foveated", 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnUpdate, foveated_clock, "foveated-clock", 1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnUpdate, foveated_sigma, "foveated-sigma", 1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnUpdate, egocentric, "egocentric", 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnUpdate, compact, "compact", 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnUpdate, paper, "paper", 1)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_DdqnInference, foveated, "foveated")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnInference, foveated_clock, "foveated-clock")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnInference, foveated_sigma, "foveated-sigma")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnInference, egocentric, "egocentric")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnInference, compact, "compact")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnInference, paper, "paper")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnDecision, foveated, "foveated")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnDecision, foveated_sigma, "foveated-sigma")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DdqnDecision, egocentric, "egocentric")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DdqnDecisionViews)->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrainingEpisode, any_lake_foveated, "any-lake.json", 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
BENCHMARK_CAPTURE(BM_TrainingEpisode, any_lake_foveated_2threads, "any-lake.json", 2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
BENCHMARK_CAPTURE(BM_TrainingEpisode, any_lake_foveated_sigma, "any-lake.json", 1, "foveated-sigma")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
BENCHMARK_CAPTURE(BM_TrainingEpisode, any_lake_foveated_sigma_2threads, "any-lake.json", 2,
                  "foveated-sigma")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
BENCHMARK_CAPTURE(BM_TrainingEpisode, ypacarai_egocentric, "paper-ok-r2.json", 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

}  // namespace
}  // namespace lakewatch
