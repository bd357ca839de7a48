#include "cli/field_simulator.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/atomic_file.h"
#include "core/config_json.h"
#include "core/episode.h"
#include "core/map_library.h"
#include "core/rng.h"
#include "core/scenario.h"
#include "core/sensor.h"
#include "missions/map_upload.h"
#include "rl/ddqn_learner.h"
#include "rl/ddqn_planner.h"
#include "rl/policy_library.h"

// Last: <httplib.h> pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

namespace lakewatch {

using nlohmann::json;

namespace {

// JSON over HTTP with the server's error shape turned into a Status, and lost
// connections retried until `retry_seconds` have passed without an answer.
class ApiClient {
 public:
  ApiClient(const FieldSimOptions& o, int* retries)
      : client_(o.server), token_(o.token), retry_seconds_(o.retry_seconds), retries_(retries) {
    client_.set_connection_timeout(2, 0);
    client_.set_read_timeout(60, 0);
    if (!token_.empty()) client_.set_bearer_token_auth(token_);
  }
  bool valid() const { return client_.is_valid(); }

  Result<json> Call(const std::string& method, const std::string& path, const json& body = json()) {
    const auto start = std::chrono::steady_clock::now();
    const std::string text = body.is_null() ? std::string() : body.dump();
    for (;;) {
      httplib::Result res =
          method == "GET" ? client_.Get(path) : client_.Post(path, text, "application/json");
      if (res) {
        if (res->status >= 400) {
          std::string message = res->body;
          try {
            const json e = json::parse(res->body);
            message = e.value("error_code", "") + ": " + e.value("message", "");
          } catch (const json::exception&) {
          }
          return Status::InvalidArgument(method + " " + path + ": " + std::to_string(res->status) +
                                         " " + message);
        }
        try {
          return json::parse(res->body);
        } catch (const json::exception& e) {
          return Status::InvalidArgument(method + " " + path +
                                         ": the answer is not JSON: " + e.what());
        }
      }
      const double waited =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (waited > retry_seconds_)
        return Status::Unavailable(method + " " + path + ": cannot reach the server (" +
                                   httplib::to_string(res.error()) + ") for " +
                                   std::to_string(static_cast<int>(waited)) + " s");
      ++*retries_;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }

 private:
  httplib::Client client_;
  std::string token_;
  double retry_seconds_;
  int* retries_;
};

json MapUpload(const GridMap& map) {
  json grid = json::array();
  for (int r = 0; r < map.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < map.cols(); ++c) row.push_back(map.IsWater({r, c}) ? 1 : 0);
    grid.push_back(row);
  }
  json upload = {{"name", map.name()}, {"grid", grid}};
  if (map.geo())
    upload["georeference"] = {{"origin_lon", map.geo()->origin_lon},
                              {"origin_lat", map.geo()->origin_lat},
                              {"cell_size_m", map.geo()->cell_size_m}};
  return upload;
}

// Continuing a mission made anywhere (the page, another tool): the lake takes the
// mission's map, vehicles (names, sensor SDs, start cells), budget and config from the
// server, so that its boats are the mission's and can follow the moves the server plans.
Status AdoptMission(ApiClient& api, const std::string& id, FieldSimOptions& o,
                    std::vector<std::string>& names) {
  Result<json> got = api.Call("GET", "/api/v1/missions/" + id);
  if (!got.ok()) return got.status();
  const json& m = got.value();
  if (m.value("mode", "") != "field")
    return Status::InvalidArgument("mission " + id +
                                   " is a simulation: field-sim drives field missions");
  const json& spec = m["spec"];
  Result<GridMap> map = spec["map"].is_object()
                            ? LoadMapUpload(spec["map"], spec["map"].value("name", "uploaded"))
                            : LoadBuiltinMap(spec["map"].get<std::string>());
  if (!map.ok()) return map.status().WithContext("mission " + id + "'s map");
  Result<json> first = api.Call("GET", "/api/v1/missions/" + id + "/steps?from=0&to=0");
  if (!first.ok()) return first.status();
  // The mission's dynamics, with this run's lake (its seed and ground truth: the flags').
  EnvironmentConfig config = o.config;
  json dynamics = spec.value("config", json::object());
  if (dynamics.is_object()) {
    dynamics.erase("seed");
    dynamics.erase("ground_truth");
    if (!dynamics.empty())
      LW_RETURN_IF_ERROR(ApplyJson(dynamics, config).WithContext("mission " + id + "'s config"));
  }
  config.fleet.sensor_sds.clear();
  config.fleet.random_sds = false;
  config.fleet.deployment = Deployment::kAssigned;
  config.fleet.deployment_cells.clear();
  names.clear();
  const json& starts = first.value()["items"][0]["positions"];
  for (size_t i = 0; i < spec["vehicles"].size(); ++i) {
    names.push_back(spec["vehicles"][i]["name"].get<std::string>());
    config.fleet.sensor_sds.push_back(spec["vehicles"][i]["sd"].get<double>());
    config.fleet.deployment_cells.push_back({starts[i][0].get<int>(), starts[i][1].get<int>()});
  }
  if (spec.contains("budget")) config.fleet.budget = spec["budget"].get<double>();
  o.config = config;
  o.map = map.take();
  o.builtin_map = !spec["map"].is_object();
  return Status::Ok();
}

std::vector<Cell> Positions(const Episode& e) {
  std::vector<Cell> out;
  for (const AgentState& a : e.agents()) out.push_back(a.position);
  return out;
}

std::string CellText(const Cell& c) {
  return "(" + std::to_string(c.row) + ", " + std::to_string(c.col) + ")";
}

}  // namespace

std::string SimulatedVehicleName(int agent) { return "asv-" + std::to_string(agent); }

namespace {
// A reading as a boat posts it, at the centre of its cell.
json ReadingAt(const GridMap& map, const Cell& cell, const std::string& vehicle, double value,
               double time) {
  const LonLat p = *map.CellCenter(cell);
  return {{"vehicle", vehicle}, {"lon", p.lon}, {"lat", p.lat}, {"value", value}, {"time", time}};
}
}  // namespace

json LakeDocument(const Episode& lake, const json& mission) {
  const GridMap& map = lake.map();
  const GeoReference& geo = *map.geo();
  json truth = json::array();
  for (int r = 0; r < map.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < map.cols(); ++c)
      row.push_back(map.IsWater({r, c}) ? json(lake.ground_truth()[map.index({r, c})]) : json());
    truth.push_back(std::move(row));
  }
  json vehicles = json::array();
  for (const AgentState& a : lake.agents()) vehicles.push_back({{"sd", a.sd}});
  return {{"mission", mission},
          {"lake",
           {{"rows", map.rows()},
            {"cols", map.cols()},
            {"georeference",
             {{"origin_lon", geo.origin_lon},
              {"origin_lat", geo.origin_lat},
              {"cell_size_m", geo.cell_size_m}}},
            {"truth", std::move(truth)},
            {"vehicles", std::move(vehicles)}}}};
}

json LakeReading(const Episode& lake, int agent, const std::string& name) {
  const AgentState& a = lake.agents()[agent];
  return ReadingAt(lake.map(), a.position, name.empty() ? SimulatedVehicleName(agent) : name,
                   a.last_reading, static_cast<double>(lake.t()));
}

Result<FieldSimReport> RunFieldSim(const FieldSimOptions& options,
                                   const std::function<void(const std::string&)>& progress) {
  FieldSimReport report;
  FieldSimOptions o = options;
  ApiClient api(o, &report.retries);
  if (!api.valid()) return Status::InvalidArgument("server: \"" + o.server + "\" is not a URL");
  std::vector<std::string> names;  // the boats' names (a new mission: asv-0, asv-1, ...)
  if (!o.mission.empty()) LW_RETURN_IF_ERROR(AdoptMission(api, o.mission, o, names));
  if (!o.map.geo())
    return Status::InvalidArgument(
        "map " + o.map.name() +
        " has no georeference (boats report lon/lat): use --map or a GeoJSON "
        "--map-file");
  EnvironmentConfig config = o.config;
  config.fleet.full_action_mask = true;  // what a field mission plans with
  Result<Scenario> scenario = Scenario::Create(config, o.map);
  if (!scenario.ok()) return scenario.status();
  const Scenario& s = scenario.value();
  Episode lake(s, o.episode);  // the simulated lake: ground truth, deployment, sensor noise
  const int n = s.num_agents();
  for (int i = static_cast<int>(names.size()); i < n; ++i) names.push_back(SimulatedVehicleName(i));
  auto name = [&names](int i) { return names[i]; };

  std::string id = o.mission;
  if (id.empty()) {
    json vehicles = json::array();
    for (int i = 0; i < n; ++i) {
      const LonLat p = *o.map.CellCenter(lake.agents()[i].position);
      vehicles.push_back({{"name", name(i)},
                          {"sd", lake.agents()[i].sd},
                          {"start", {{"lon", p.lon}, {"lat", p.lat}}}});
    }
    json spec = {{"mode", "field"},          {"planner", o.planner},
                 {"seed", config.seed},      {"episode", o.episode},
                 {"epsilon", o.epsilon},     {"budget", config.fleet.budget},
                 {"config", ToJson(config)}, {"vehicles", vehicles}};
    spec["map"] = o.builtin_map ? json(o.map.name()) : MapUpload(o.map);
    if (!o.policy.empty()) spec["policy"] = o.policy;
    if (!o.write_lake.empty()) {
      LW_RETURN_IF_ERROR(WriteFileAtomically(o.write_lake, LakeDocument(lake, spec).dump()));
      report.lake_written = true;
      return report;
    }
    Result<json> created = api.Call("POST", "/api/v1/missions", spec);
    if (!created.ok()) return created.status();
    id = created.value()["id"].get<std::string>();
  }
  report.mission = id;
  const std::string base = "/api/v1/missions/" + id;

  // One batch of readings; a refused one ends the run (a simulated lake makes none). A
  // batch resent after a lost answer comes back as duplicates: counted once.
  auto post = [&](const json& readings) -> Status {
    Result<json> r = api.Call("POST", base + "/readings", {{"readings", readings}});
    if (!r.ok()) return r.status();
    for (const json& item : r.value()["items"])
      if (item["status"] == "refused")
        return Status::InvalidArgument("reading " + readings[item["index"].get<int>()].dump() +
                                       " was refused: " + item["reason"].get<std::string>());
    report.readings_sent += static_cast<int>(readings.size());
    return Status::Ok();
  };
  json start = json::array();
  for (int i = 0; i < n; ++i) start.push_back(LakeReading(lake, i, name(i)));
  report.trajectory.push_back(Positions(lake));

  // Continuing a mission: the lake follows the steps the server recorded (the same moves
  // draw the same noise), checked before anything is posted, then the loop goes on.
  size_t recorded_steps = 1;
  if (!o.mission.empty()) {
    Result<json> steps = api.Call("GET", base + "/steps");
    if (!steps.ok()) return steps.status();
    const json& recorded = steps.value()["items"];
    recorded_steps = recorded.size();
    for (size_t t = 0; t < recorded.size(); ++t) {
      if (t > 0) {
        std::vector<int> actions(n, -1);
        for (int i = 0; i < n; ++i) actions[i] = recorded[t]["actions"][i].get<int>();
        for (int i = 0; i < n; ++i)
          if (lake.agents()[i].active && actions[i] < 0)
            return Status::InvalidArgument("mission " + id + ", step " + std::to_string(t) + ": " +
                                           name(i) + " did not report: the lake cannot follow it");
        lake.Step(actions);
        report.trajectory.push_back(Positions(lake));
      }
      for (int i = 0; i < n; ++i) {
        const Cell at{recorded[t]["positions"][i][0].get<int>(),
                      recorded[t]["positions"][i][1].get<int>()};
        if (!(at == lake.agents()[i].position))
          return Status::InvalidArgument(
              "mission " + id + " does not follow this lake (another seed, " +
              "episode or config?): at step " + std::to_string(t) + " " + name(i) + " is at " +
              CellText(at) + ", the lake's at " + CellText(lake.agents()[i].position));
        // The same lake reads the same values where it sampled (its truth and noise).
        const json& read = recorded[t]["readings"];
        if (read.is_array() && !read[i].is_null() && lake.agents()[i].sampled_last &&
            std::abs(read[i].get<double>() - lake.agents()[i].last_reading) > 1e-9)
          return Status::InvalidArgument(
              "mission " + id + " does not follow this lake (another seed, episode or " +
              "config, or readings of real boats?): at step " + std::to_string(t) + " " + name(i) +
              " read " + std::to_string(read[i].get<double>()) + ", the lake reads " +
              std::to_string(lake.agents()[i].last_reading));
      }
    }
  }
  // Step 0: every vehicle's reading at its start cell (when continuing a mission that has
  // not moved yet, those already taken are duplicates, ignored).
  if (recorded_steps == 1) {
    if (Status st = post(start); !st.ok()) return st;
  }

  // --reading-hz: each boat's clock (seconds) and the stream of its logged readings' noise.
  std::vector<double> clock(n, 0.0), travelled(n, 0.0);
  Rng logged_noise = Rng::ForStream(config.seed, o.episode, Stream::kSensorNoise, 1);
  while (!lake.done() && (o.stop_at_step <= 0 || lake.t() < o.stop_at_step)) {
    const auto asked = std::chrono::steady_clock::now();
    Result<json> plan = api.Call("GET", base + "/next");
    if (!plan.ok()) return plan.status();
    report.next_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - asked)
            .count());
    std::vector<int> actions(n, -1);
    for (int i = 0; i < n; ++i) {
      const json& v = plan.value()["vehicles"][i];
      if (v["active"] != lake.agents()[i].active)
        return Status::InvalidArgument(
            "step " + std::to_string(lake.t()) + ": the server has vehicle " + name(i) +
            (v["active"].get<bool>() ? " active" : " done") + ", the lake the other way");
      if (lake.agents()[i].active) actions[i] = v["action"].get<int>();
    }
    const std::vector<Cell> from = Positions(lake);
    lake.Step(actions);  // the boats go where they were sent; the lake reads their sensors
    json readings = json::array();
    for (int i = 0; i < n; ++i) {
      if (!lake.agents()[i].sampled_last) continue;
      if (o.reading_hz <= 0.0) {
        readings.push_back(LakeReading(lake, i, name(i)));
        continue;
      }
      // The leg from `from` to where the boat is now, one of the eight directions, logged at
      // reading_hz: reading j of k at fraction f = j / k of the way (the last where it
      // arrives), in the cell of the leg it is nearest then.
      const Cell to = lake.agents()[i].position;
      const int dr = to.row - from[i].row, dc = to.col - from[i].col;
      const int cells = std::max(std::abs(dr), std::abs(dc));
      const double seconds = std::hypot(dr, dc) * o.map.geo()->cell_size_m / o.speed_m_s;
      const int k = std::max(1, static_cast<int>(std::lround(seconds * o.reading_hz)));
      const int sr = (dr > 0) - (dr < 0), sc = (dc > 0) - (dc < 0);
      int hops = 0;  // of this leg, taken
      for (int j = 1; j <= k; ++j) {
        const double f = static_cast<double>(j) / k;
        const int m = cells == 0 ? 0 : static_cast<int>(std::lround(f * cells));
        // The server moves the boat a cell at a time and takes it out after the hop that
        // passes its budget (Episode::StepTo): what it would refuse is not sent.
        bool out = false;
        for (; hops < m && !out; ++hops) {
          out = travelled[i] > config.fleet.budget;
          if (!out) travelled[i] += std::sqrt(static_cast<double>(sr * sr + sc * sc));
        }
        if (out) break;
        const Cell at{from[i].row + m * sr, from[i].col + m * sc};
        const double truth = lake.ground_truth()[o.map.index(at)];
        readings.push_back(ReadingAt(
            o.map, at, name(i),
            SensorReading(truth, lake.agents()[i].sd, logged_noise, config.fleet.sensor_noise),
            clock[i] + f * seconds));
      }
      clock[i] += seconds;
    }
    if (Status st = post(readings); !st.ok()) return st;
    report.trajectory.push_back(Positions(lake));
    if (progress)
      progress("step " + std::to_string(lake.t()) + ": " + std::to_string(readings.size()) +
               " readings, " + std::to_string(lake.num_active()) + " vehicles active");
  }
  report.steps = lake.t();
  report.finished = lake.done();

  // The server's map against the lake's truth.
  Result<json> cells = api.Call("GET", base + "/map.geojson");
  if (!cells.ok()) return cells.status();
  std::vector<double> server_mean(o.map.size(), 0.0);
  for (const json& f : cells.value()["features"]) {
    const json& p = f["properties"];
    server_mean[o.map.index({p["row"].get<int>(), p["col"].get<int>()})] = p["mean"].get<double>();
  }
  report.metrics =
      ComputeStepMetrics(lake.ground_truth(), server_mean, o.map.water_indices(), config.metrics);
  if (!o.compare || !report.finished) return report;

  // The same seed in simulation mode: planner and lake in one process, no server.
  report.compared = true;
  std::shared_ptr<DdqnLearner> learner;
  if (o.planner == "ddqn") {
    Result<std::string> path = BundledPolicyPath(o.policy.empty() ? kBundledPolicy : o.policy);
    if (!path.ok()) return path.status();
    Result<std::unique_ptr<DdqnLearner>> loaded = DdqnLearner::FromPolicyFile(path.value(), o.map);
    if (!loaded.ok()) return loaded.status();
    ConfigureTorchForCpu();
    learner = std::shared_ptr<DdqnLearner>(loaded.take());
  }
  Result<std::unique_ptr<Planner>> planner =
      PlannersWithDdqn(learner, o.epsilon)(o.planner, s.config());
  if (!planner.ok()) return planner.status();
  Episode sim(s, o.episode);
  planner.value()->Reset(sim);
  std::vector<std::vector<Cell>> simulated = {Positions(sim)};
  while (!sim.done()) {
    sim.Step(planner.value()->Act(sim));
    simulated.push_back(Positions(sim));
  }
  report.simulation_metrics = sim.metrics();
  // The server keeps its maps in float: compare like with like, and say how far apart.
  std::vector<double> sim_mean_float(sim.mean_map().begin(), sim.mean_map().end());
  for (double& v : sim_mean_float) v = static_cast<float>(v);
  const StepMetrics like =
      ComputeStepMetrics(sim.ground_truth(), sim_mean_float, o.map.water_indices(), config.metrics);
  report.max_metric_difference = std::max(
      {std::abs(like.rmse - report.metrics.rmse),
       std::abs(like.wrmse_peaks - report.metrics.wrmse_peaks),
       std::abs(like.r2 - report.metrics.r2), std::abs(sim.metrics().rmse - report.metrics.rmse),
       std::abs(sim.metrics().wrmse_peaks - report.metrics.wrmse_peaks)});

  // The trajectory the server recorded, the lake's and the simulation's must be one.
  Result<json> steps = api.Call("GET", base + "/steps");
  if (!steps.ok()) return steps.status();
  const json& recorded = steps.value()["items"];
  report.same_trajectory = true;
  auto differ = [&](const std::string& what) {
    if (report.first_difference.empty()) report.first_difference = what;
    report.same_trajectory = false;
  };
  if (simulated.size() != report.trajectory.size())
    differ("the simulation took " + std::to_string(simulated.size() - 1) + " steps, the field " +
           "mission " + std::to_string(report.trajectory.size() - 1));
  if (recorded.size() != report.trajectory.size())
    differ("the server recorded " + std::to_string(recorded.size()) + " steps, the lake made " +
           std::to_string(report.trajectory.size()));
  for (size_t t = 0; t < std::min(simulated.size(), report.trajectory.size()); ++t)
    for (int i = 0; i < n; ++i) {
      if (!(simulated[t][i] == report.trajectory[t][i]))
        differ("step " + std::to_string(t) + ", " + name(i) + ": simulation " +
               CellText(simulated[t][i]) + ", field " + CellText(report.trajectory[t][i]));
      if (t < recorded.size()) {
        const Cell at{recorded[t]["positions"][i][0].get<int>(),
                      recorded[t]["positions"][i][1].get<int>()};
        if (!(at == report.trajectory[t][i]))
          differ("step " + std::to_string(t) + ", " + name(i) + ": the server recorded " +
                 CellText(at) + ", the lake " + CellText(report.trajectory[t][i]));
      }
    }
  return report;
}

}  // namespace lakewatch
