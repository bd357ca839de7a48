// One 760x1160 map frame (GP mean, four trajectories, title, colorbar, legend)
// rendered off-screen and encoded as PNG, one core, the context made once.
// Baseline in the same run: the encode alone.
#include <benchmark/benchmark.h>

#include "core/map_library.h"
#include "planners/random_walker.h"
#include "planners/run_episode.h"
#include "render/map_renderer.h"

namespace lakewatch {
namespace {

struct Frame {
  MapSnapshot snapshot;
  FrameText text{"ypacarai | random | step 41 | RMSE 0.0337",
                 "GP mean",
                 {"SD 0.007", "SD 0.020", "SD 0.056", "SD 0.091"}};
};

Frame MakeFrame() {
  Frame f;
  const Scenario scenario =
      Scenario::Create(EnvironmentConfig{}, LoadBuiltinMap("ypacarai").take()).take();
  Episode episode(scenario, 0);
  RandomWalker walker;
  const EpisodeRecord record = RunEpisodeToEnd(episode, walker);
  MapSnapshot& s = f.snapshot;
  s.rows = scenario.map().rows();
  s.cols = scenario.map().cols();
  s.water = scenario.map().water();
  s.values = record.final_mean;
  s.sds = record.sds;
  s.trajectories.assign(s.sds.size(), {});
  for (const StepRecord& step : record.steps)
    for (size_t a = 0; a < s.sds.size(); ++a) s.trajectories[a].push_back(step.positions[a]);
  return f;
}

void BM_RenderAndEncodeFrame(benchmark::State& state) {
  const Frame f = MakeFrame();
  OffscreenContext* context = OffscreenContext::ForThisThread().value();
  for (auto _ : state) {
    const Image img = RenderFrame(*context, f.snapshot, f.text, 760, 1160).take();
    benchmark::DoNotOptimize(EncodePng(img).value().size());
  }
}

void BM_EncodeFrameOnly(benchmark::State& state) {
  const Frame f = MakeFrame();
  const Image img =
      RenderFrame(*OffscreenContext::ForThisThread().value(), f.snapshot, f.text, 760, 1160).take();
  for (auto _ : state) benchmark::DoNotOptimize(EncodePng(img).value().size());
}

BENCHMARK(BM_RenderAndEncodeFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodeFrameOnly)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lakewatch
