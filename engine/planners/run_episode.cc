#include "planners/run_episode.h"

namespace lakewatch {

EpisodeRecord RunEpisodeToEnd(Episode& episode, Planner& planner,
                              const std::function<void(const Episode&)>& on_step, bool with_maps) {
  planner.Reset(episode);
  EpisodeRecord record = BeginRecord(episode, planner.name(), with_maps);
  if (on_step) on_step(episode);
  while (!episode.done()) {
    episode.Step(planner.Act(episode));
    record.steps.push_back(CaptureStep(episode, with_maps));
    if (on_step) on_step(episode);
  }
  FinishRecord(episode, record);
  return record;
}

}  // namespace lakewatch
