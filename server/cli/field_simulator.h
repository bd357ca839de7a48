// The field-mode simulator client: drives a field mission on a Lakewatch server over its
// HTTP API from a simulated lake, as boats would -- the vehicles start where the lake's
// episode deploys them, report the lake's noisy readings where they are, ask for their
// next waypoints and go there -- so the whole field path is exercised without boats.
// A request that cannot reach the server is retried (readings are idempotent: the server
// ignores a (vehicle, time) it has), so a server restarted mid-mission is ridden through.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/grid_map.h"
#include "core/metrics.h"
#include "core/status.h"

namespace lakewatch {

struct FieldSimOptions {
  std::string server = "http://127.0.0.1:8080";
  std::string token;         // bearer token, when the server wants one
  EnvironmentConfig config;  // the lake's (and mission's) environment
  GridMap map;               // the lake
  bool builtin_map = true;   // the server knows it by name; else it is uploaded
  std::string planner = "ddqn";
  std::string policy;  // ddqn: a bundled policy's name ("" = the default)
  double epsilon = 0.0;
  uint64_t episode = 0;
  double retry_seconds = 30.0;  // how long an unreachable server is waited for
  // Continue this mission instead of creating one: its map, vehicles, budget and config
  // are the lake's (map and config above are then left aside).
  std::string mission;
  int stop_at_step = 0;  // stop once the mission reaches this step (0: the end)
  bool compare = false;  // also run the same seed in simulation mode, in-process
  // 0: one reading a step, where the boat arrives (the lake's own). Else boats log at this
  // rate while they travel at speed_m_s, each reading where the boat is then (a boat's
  // logger through fine cells: several readings a cell, and the cells on the way).
  double reading_hz = 0.0;
  double speed_m_s = 1.5;
  // Write the lake and the mission's spec here and stop (nothing is sent to the server): a
  // fake boat (scripts/fake-rover) reads its ground truth from it.
  std::string write_lake;
};

struct FieldSimReport {
  std::string mission;
  int steps = 0;
  bool finished = false;  // the budget was spent (else stopped at stop_at_step)
  int readings_sent = 0;
  int retries = 0;                            // requests sent again after a lost connection
  std::vector<std::vector<Cell>> trajectory;  // the lake's positions, step 0 first
  StepMetrics metrics;  // the server's final map against the lake's ground truth
  // --compare: the simulation-mode run of the same seed and episode.
  bool compared = false;
  bool same_trajectory = false;
  std::string first_difference;  // empty when none
  StepMetrics simulation_metrics;
  double max_metric_difference = 0.0;
  std::vector<double> next_ms;  // how long each GET .../next took to answer, in order
  bool lake_written = false;    // write_lake: done, nothing else ran
};

class Episode;

// The name field-sim gives the lake's agent i, and the reading that agent reports where it is
// now ({vehicle, lon, lat, value, time = the step}): what a boat would post.
std::string SimulatedVehicleName(int agent);
nlohmann::json LakeReading(const Episode& lake, int agent, const std::string& name = "");

// The lake for a fake boat: {"mission": the spec field-sim would POST, "lake": {rows, cols,
// georeference, truth (rows of values, null on land), vehicles [{sd}]}}.
nlohmann::json LakeDocument(const Episode& lake, const nlohmann::json& mission);

// `progress` gets one line per step.
Result<FieldSimReport> RunFieldSim(const FieldSimOptions& options,
                                   const std::function<void(const std::string&)>& progress = {});

}  // namespace lakewatch
