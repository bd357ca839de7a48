#include "evaluation/evaluation.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <thread>

#include "core/config_json.h"
#include "core/episode.h"
#include "planners/planner_factory.h"

namespace lakewatch {

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double upper = v[mid];
  return 0.5 * (*std::max_element(v.begin(), v.begin() + mid) + upper);
}

EpisodeOutcome RunOne(Episode& episode, Planner& planner) {
  using Clock = std::chrono::steady_clock;
  EpisodeOutcome out;
  planner.Reset(episode);
  const double n = static_cast<double>(episode.agents().size());
  auto record = [&](double mean_reward) {
    out.metrics.push_back(episode.metrics());
    out.mean_rewards.push_back(mean_reward);
    out.active.push_back(episode.num_active());
  };
  record(0.0);
  while (!episode.done()) {
    const Clock::time_point start = Clock::now();
    episode.Step(planner.Act(episode));
    out.step_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    double reward = 0.0;
    for (const AgentState& a : episode.agents()) reward += a.acted_last ? a.last_reward : 0.0;
    record(reward / n);
    out.accumulated_reward += reward / n;
  }
  out.land_collisions = episode.land_collisions();
  out.collisions = episode.total_collisions();
  out.samples = episode.gp().num_samples();
  return out;
}

}  // namespace

GroupSummary Summarize(const std::string& planner, const std::vector<double>& sds,
                       const std::vector<const EpisodeOutcome*>& episodes, int horizon) {
  GroupSummary g;
  g.planner = planner;
  g.sds = sds;
  g.episodes = static_cast<int>(episodes.size());
  std::map<std::string, std::vector<double>> values;
  std::vector<double> step_ms;
  for (const EpisodeOutcome* e : episodes) {
    std::vector<double> rmse, wrmse, mse, wmse;
    for (const StepMetrics& m : e->metrics) {
      rmse.push_back(m.rmse);
      wrmse.push_back(m.wrmse_peaks);
      mse.push_back(m.mse);
      wmse.push_back(m.wmse_peaks);
    }
    for (const auto& [name, series] : {std::pair{"rmse", &rmse}, std::pair{"wrmse_peaks", &wrmse},
                                       std::pair{"mse", &mse}, std::pair{"wmse_peaks", &wmse}}) {
      values[std::string(name) + "_33"].push_back(ValueAtFraction(*series, 0.33));
      values[std::string(name) + "_66"].push_back(ValueAtFraction(*series, 0.66));
      values[std::string(name) + "_100"].push_back(ValueAtFraction(*series, 1.0));
    }
    values["r2_100"].push_back(e->metrics.back().r2);
    values["crmse"].push_back(CumulativeOver(rmse, horizon));
    values["cmse"].push_back(CumulativeOver(mse, horizon));
    values["return"].push_back(e->accumulated_reward);
    g.steps_mean += e->steps();
    g.land_collisions_mean += e->land_collisions;
    g.samples_mean += e->samples;
    step_ms.insert(step_ms.end(), e->step_ms.begin(), e->step_ms.end());
  }
  for (const auto& [name, v] : values) g.metrics[name] = MeanAndCi95(v);
  for (const char* name : {"rmse_100", "wrmse_peaks_100", "return"})
    g.per_episode[name] = values[name];
  for (const char* name : {"rmse", "wrmse_peaks"}) {
    std::vector<MeanCi>& out = g.series[name];
    for (int t = 0; t < horizon; ++t) {
      std::vector<double> at_t;
      for (const EpisodeOutcome* e : episodes) {
        const StepMetrics& m = e->metrics[std::min<size_t>(t, e->metrics.size() - 1)];
        at_t.push_back(std::string(name) == "rmse" ? m.rmse : m.wrmse_peaks);
      }
      out.push_back(MeanAndCi95(at_t));
    }
  }
  if (!episodes.empty()) {
    g.steps_mean /= episodes.size();
    g.land_collisions_mean /= episodes.size();
    g.samples_mean /= episodes.size();
  }
  g.step_ms_median = Median(step_ms);
  return g;
}

Result<int64_t> WorkUnits(const EvaluationSpec& spec) {
  const PlannerMaker make = spec.make_planner ? spec.make_planner : PlannerMaker(MakePlanner);
  int64_t units = 0;
  for (size_t s = 0; s < spec.sd_sets.size(); ++s) {
    EnvironmentConfig config = spec.config;
    config.fleet.sensor_sds = spec.sd_sets[s];
    for (const std::string& name : spec.planners) {
      Result<std::unique_ptr<Planner>> p = make(name, config);
      if (!p.ok()) return p.status();
      units += p.value()->CarriesStateAcrossEpisodes() ? 1 : spec.episodes;
    }
  }
  return units;
}

RunIdentity IdentityOf(const EvaluationSpec& spec) {
  RunIdentity id;
  id.config = spec.config;
  id.map_name = spec.map.name();
  id.map_rows = spec.map.rows();
  id.map_cols = spec.map.cols();
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a
  for (uint8_t w : spec.map.water()) h = (h ^ w) * 0x100000001b3ULL;
  id.water_hash = h;
  id.sd_sets = spec.sd_sets;
  id.planners = spec.planners;
  id.episodes = spec.episodes;
  id.first_episode = spec.first_episode;
  return id;
}

bool SameRun(const RunIdentity& a, const RunIdentity& b) {
  return ToJson(a.config) == ToJson(b.config) && a.map_name == b.map_name &&
         a.map_rows == b.map_rows && a.map_cols == b.map_cols && a.water_hash == b.water_hash &&
         a.sd_sets == b.sd_sets && a.planners == b.planners && a.episodes == b.episodes &&
         a.first_episode == b.first_episode;
}

Result<EvaluationResult> RunEvaluation(const EvaluationSpec& spec,
                                       const EvaluationProgress& progress) {
  if (spec.sd_sets.empty())
    return Status::InvalidArgument("evaluate: no fleet (no set of sensor SDs)");
  if (spec.planners.empty()) return Status::InvalidArgument("evaluate: no planner");
  if (spec.episodes < 1) return Status::InvalidArgument("evaluate: episodes must be at least 1");
  if (spec.shard_count < 1 || spec.shard_index < 0 || spec.shard_index >= spec.shard_count)
    return Status::InvalidArgument("evaluate: shard " + std::to_string(spec.shard_index) + " of " +
                                   std::to_string(spec.shard_count) + " does not exist");

  // One scenario per fleet; planners checked up front so that no thread fails later.
  std::vector<Scenario> scenarios;
  for (size_t s = 0; s < spec.sd_sets.size(); ++s) {
    EnvironmentConfig config = spec.config;
    config.fleet.sensor_sds = spec.sd_sets[s];
    config.fleet.random_sds = false;
    Result<Scenario> scenario = Scenario::Create(config, spec.map);
    if (!scenario.ok())
      return Status::InvalidArgument("fleet " + std::to_string(s + 1) + ": " + scenario.message());
    scenarios.push_back(scenario.take());
  }
  const PlannerMaker make = spec.make_planner ? spec.make_planner : PlannerMaker(MakePlanner);
  for (const std::string& name : spec.planners) {
    Result<std::unique_ptr<Planner>> p = make(name, spec.config);
    if (!p.ok()) return p.status();
  }

  const int per_group = spec.episodes;
  const int groups = static_cast<int>(scenarios.size() * spec.planners.size());
  const int total = groups * per_group;
  int threads =
      spec.threads > 0 ? spec.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(threads, 1);

  EvaluationResult result;
  result.config = spec.config;
  result.sd_sets = spec.sd_sets;
  result.planners = spec.planners;
  result.threads = threads;
  result.episodes.resize(total);

  // Jobs: one episode each, except for planners that carry state from one episode to
  // the next, whose episodes of a fleet form one job run in order on one instance.
  struct Job {
    int group, first, count;
  };
  std::vector<Job> jobs, sequential;
  // Units are numbered in (fleet, planner, episode) order from shard_offset; unit u runs
  // in shard u mod N.
  int64_t unit = spec.shard_offset;
  auto mine = [&]() { return unit++ % spec.shard_count == spec.shard_index; };
  std::vector<char> ran(static_cast<size_t>(total), 0);
  for (int g = 0; g < groups; ++g) {
    const int s = g / static_cast<int>(spec.planners.size());
    const int p = g % static_cast<int>(spec.planners.size());
    if (make(spec.planners[p], scenarios[s].config()).value()->CarriesStateAcrossEpisodes()) {
      if (mine()) sequential.push_back({g, 0, per_group});
    } else {
      for (int k = 0; k < per_group; ++k)
        if (mine()) jobs.push_back({g, k, 1});
    }
  }
  jobs.insert(jobs.begin(), sequential.begin(), sequential.end());  // longest first
  int share = 0;
  for (const Job& j : jobs) {
    share += j.count;
    for (int k = j.first; k < j.first + j.count; ++k) ran[j.group * per_group + k] = 1;
  }

  const auto start = std::chrono::steady_clock::now();
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto worker = [&]() {
    // Each thread keeps one Episode per fleet: its buffers are reused across episodes.
    std::vector<std::unique_ptr<Episode>> episodes(scenarios.size());
    for (int j = next++; j < static_cast<int>(jobs.size()); j = next++) {
      const Job& job = jobs[j];
      const int s = job.group / static_cast<int>(spec.planners.size());
      const int p = job.group % static_cast<int>(spec.planners.size());
      std::unique_ptr<Planner> planner = make(spec.planners[p], scenarios[s].config()).take();
      for (int k = job.first; k < job.first + job.count; ++k) {
        if (spec.cancel && spec.cancel->load()) return;
        const uint64_t index = spec.first_episode + static_cast<uint64_t>(k);
        if (!episodes[s]) {
          episodes[s] = std::make_unique<Episode>(scenarios[s], index);
        } else {
          episodes[s]->Reset(index);
        }
        EpisodeOutcome outcome = RunOne(*episodes[s], *planner);
        outcome.set = s;
        outcome.planner = p;
        outcome.episode = index;
        result.episodes[job.group * per_group + k] = std::move(outcome);
        std::lock_guard<std::mutex> lock(progress_mutex);
        ++done;
        if (progress) progress(done, share);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (spec.cancel && spec.cancel->load()) return Status::InvalidArgument("evaluate: stopped");
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  result.run = IdentityOf(spec);
  result.shard_index = spec.shard_index;
  result.shard_count = spec.shard_count;
  if (spec.shard_count > 1) {  // only this shard's episodes; merge summarizes
    std::vector<EpisodeOutcome> own;
    for (size_t i = 0; i < result.episodes.size(); ++i)
      if (ran[i]) own.push_back(std::move(result.episodes[i]));
    result.episodes = std::move(own);
    return result;
  }
  const int horizon = spec.config.max_steps();
  for (int g = 0; g < groups; ++g) {
    std::vector<const EpisodeOutcome*> members;
    for (int k = 0; k < per_group; ++k) members.push_back(&result.episodes[g * per_group + k]);
    const int s = g / static_cast<int>(spec.planners.size());
    const int p = g % static_cast<int>(spec.planners.size());
    result.groups.push_back(Summarize(spec.planners[p], spec.sd_sets[s], members, horizon));
  }
  return result;
}

}  // namespace lakewatch
