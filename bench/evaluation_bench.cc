// The paper's Table 4 comparison as one benchmark: 3 planners x 3 agent
// combinations x 100 episodes with the paper-era settings, every core, wall time.
// Runs on the reference grid when ../shared is there, else on the built-in map.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "core/map_library.h"
#include "evaluation/evaluation.h"

namespace lakewatch {
namespace {

void BM_Table4Evaluation(benchmark::State& state) {
  Result<EvaluationSpec> suite =
      LoadEvaluationSuite(std::string(LAKEWATCH_SOURCE_DIR) + "/configs/eval/paper-table4.json");
  if (!suite.ok()) {
    state.SkipWithError(suite.message().c_str());
    return;
  }
  EvaluationSpec spec = suite.take();
  const std::string grid = std::string(LAKEWATCH_SHARED_DIR) + "/reference/maps/ypacarai_58x38.csv";
  spec.map =
      std::filesystem::exists(grid) ? LoadMapFile(grid).take() : LoadBuiltinMap("ypacarai").take();
  spec.episodes = static_cast<int>(state.range(0));
  spec.threads = 0;
  int64_t episodes = 0;
  for (auto _ : state) {
    Result<EvaluationResult> r = RunEvaluation(spec);
    if (!r.ok()) {
      state.SkipWithError(r.message().c_str());
      return;
    }
    episodes += static_cast<int64_t>(r.value().episodes.size());
  }
  state.counters["episodes/s"] =
      benchmark::Counter(static_cast<double>(episodes), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Table4Evaluation)->Arg(100)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace lakewatch
