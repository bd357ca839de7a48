// Field mode's round trip (issue target: <= 5 ms on loopback for 4 vehicles): POST one
// reading per vehicle to a field mission, then GET the next waypoints, against a real
// server (SQLite commit of every batch and plan included). The lake between round trips
// (moving the simulated boats, drawing their readings) is not timed. Baseline in the
// same run: the engine's share of that work in process (StepTo + the planner's Act),
// with no HTTP and no database.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/field_simulator.h"
#include "core/episode.h"
#include "core/map_library.h"
#include "core/scenario.h"
#include "http/api_server.h"
#include "rl/ddqn_learner.h"
#include "rl/ddqn_planner.h"
#include "rl/policy_library.h"

// Last: <httplib.h> pulls in <resolv.h> (see server/http/api_server.cc).
#include <httplib.h>

namespace lakewatch {
namespace {

using nlohmann::json;

EnvironmentConfig FieldConfig() {
  EnvironmentConfig config;
  config.seed = 3;
  config.fleet.full_action_mask = true;
  return config;
}

void BM_FieldReadingsAndNextRoundTrip(benchmark::State& state, const std::string& planner) {
  ServerOptions options;
  options.port = 0;
  options.ws_port = 0;
  options.data_dir = (std::filesystem::temp_directory_path() / "lakewatch_bench_field").string();
  std::filesystem::remove_all(options.data_dir);
  std::unique_ptr<ApiServer> server = ApiServer::Start(options).take();
  httplib::Client http("127.0.0.1", server->port());
  const Scenario scenario =
      Scenario::Create(FieldConfig(), LoadBuiltinMap("ypacarai").take()).take();
  std::unique_ptr<Episode> lake;
  std::string base;
  json plan;
  uint64_t episode = 0;
  int64_t trips = 0;
  auto start_mission = [&] {
    lake = std::make_unique<Episode>(scenario, episode++);
    json vehicles = json::array(), readings = json::array();
    for (int i = 0; i < 4; ++i) {
      const AgentState& a = lake->agents()[i];
      vehicles.push_back({{"name", SimulatedVehicleName(i)},
                          {"sd", a.sd},
                          {"start", {{"cell", {a.position.row, a.position.col}}}}});
      readings.push_back(LakeReading(*lake, i));
    }
    const json spec = {{"mode", "field"},
                       {"planner", planner},
                       {"seed", 3},
                       {"episode", lake->episode_index()},
                       {"vehicles", vehicles}};
    auto created = http.Post("/api/v1/missions", spec.dump(), "application/json");
    base = "/api/v1/missions/" + json::parse(created->body)["id"].get<std::string>();
    http.Post(base + "/readings", json{{"readings", readings}}.dump(), "application/json");
    plan = json::parse(http.Get(base + "/next")->body);
  };
  start_mission();
  for (auto _ : state) {
    state.PauseTiming();
    if (lake->done()) start_mission();
    std::vector<int> actions(4, -1);
    for (int i = 0; i < 4; ++i)
      if (lake->agents()[i].active) actions[i] = plan["vehicles"][i]["action"].get<int>();
    lake->Step(actions);
    json readings = json::array();
    for (int i = 0; i < 4; ++i)
      if (lake->agents()[i].sampled_last) readings.push_back(LakeReading(*lake, i));
    const std::string body = json{{"readings", readings}}.dump();
    state.ResumeTiming();
    auto posted = http.Post(base + "/readings", body, "application/json");
    auto next = http.Get(base + "/next");
    if (!posted || posted->status != 200 || !next || next->status != 200) {
      state.SkipWithError("a request failed");
      break;
    }
    state.PauseTiming();
    plan = json::parse(next->body);
    ++trips;
    state.ResumeTiming();
  }
  state.counters["round_trips/s"] =
      benchmark::Counter(static_cast<double>(trips), benchmark::Counter::kIsRate);
  server.reset();
  std::filesystem::remove_all(options.data_dir);
}
BENCHMARK_CAPTURE(BM_FieldReadingsAndNextRoundTrip, ddqn, std::string("ddqn"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FieldReadingsAndNextRoundTrip, random, std::string("random"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_FieldStepAndPlanInProcess(benchmark::State& state, const std::string& name) {
  const Scenario scenario =
      Scenario::Create(FieldConfig(), LoadBuiltinMap("ypacarai").take()).take();
  std::shared_ptr<DdqnLearner> learner;
  if (name == "ddqn") {
    learner = std::shared_ptr<DdqnLearner>(
        DdqnLearner::FromPolicyFile(BundledPolicyPath().value(), scenario.map()).take());
    ConfigureTorchForCpu();
  }
  std::unique_ptr<Planner> planner = PlannersWithDdqn(learner, 0.0)(name, scenario.config()).take();
  std::vector<std::optional<ReportedReading>> pending(4);
  std::unique_ptr<Episode> lake, field;
  uint64_t episode = 0;
  auto start = [&] {
    lake = std::make_unique<Episode>(scenario, episode);
    field = std::make_unique<Episode>(scenario, episode++,
                                      [&](int a, const Cell&) { return pending[a]; });
    for (int i = 0; i < 4; ++i) pending[i] = ReportedReading{lake->agents()[i].last_reading};
    field->AddStartReadings({0, 1, 2, 3});
    planner->Reset(*field);
  };
  start();
  std::vector<int> actions = planner->Act(*field);
  for (auto _ : state) {
    state.PauseTiming();
    if (lake->done()) {
      start();
      actions = planner->Act(*field);
    }
    lake->Step(actions);
    std::vector<std::optional<Cell>> cells(4);
    for (int i = 0; i < 4; ++i)
      if (lake->agents()[i].sampled_last) {
        cells[i] = lake->agents()[i].position;
        pending[i] = ReportedReading{lake->agents()[i].last_reading};
      }
    state.ResumeTiming();
    field->StepTo(cells);
    actions = planner->Act(*field);
  }
}
BENCHMARK_CAPTURE(BM_FieldStepAndPlanInProcess, ddqn, std::string("ddqn"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FieldStepAndPlanInProcess, random, std::string("random"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace lakewatch
