// Field mode over the real HTTP API: the simulator client drives a field mission for a
// whole budget and must meet simulation mode step for step; bad readings are refused one
// by one while the rest of the batch is kept; a server killed with -9 mid-mission comes
// back with every reading and the mission goes on.
#include <cmath>
#include <cstdio>
#include <fstream>

#include "cli/field_simulator.h"
#include "core/action.h"
#include "core/json_file.h"
#include "core/map_library.h"
#include "rl/distributed_training.h"
#include "server/server_fixture.h"

namespace lakewatch {
namespace {

using nlohmann::json;

FieldSimOptions SimOptions(int port, const std::string& planner, uint64_t seed, uint64_t episode) {
  FieldSimOptions o;
  o.server = "http://127.0.0.1:" + std::to_string(port);
  o.config.seed = seed;
  o.map = LoadBuiltinMap("ypacarai").take();
  o.planner = planner;
  o.episode = episode;
  o.compare = true;
  return o;
}

int CsvRows(const std::string& csv) {
  int rows = 0;
  for (char c : csv) rows += c == '\n';
  return rows - 1;  // the header
}

TEST(FieldMission, SimulatorClientOverHttpMatchesSimulationModeForAWholeBudget) {
  testing::TestServer srv("field_sim");
  ASSERT_TRUE(srv.server);
  for (const std::string planner : {"ddqn", "random", "pso"}) {
    Result<FieldSimReport> r = RunFieldSim(SimOptions(srv.server->port(), planner, 3, 2));
    ASSERT_TRUE(r.ok()) << planner << ": " << r.message();
    const FieldSimReport& rep = r.value();
    EXPECT_TRUE(rep.same_trajectory) << planner << ": " << rep.first_difference;
    EXPECT_GT(rep.steps, 30) << planner;  // the budget, spent (100 cells, 2-cell moves)
    EXPECT_LT(rep.max_metric_difference, 1e-6) << planner;
    EXPECT_NEAR(rep.metrics.rmse, rep.simulation_metrics.rmse, 1e-6) << planner;
    EXPECT_NEAR(rep.metrics.wrmse_peaks, rep.simulation_metrics.wrmse_peaks, 1e-6) << planner;
    EXPECT_GT(rep.metrics.rmse, 0.0);
    const json state = srv.Get("/api/v1/missions/" + rep.mission).body;
    EXPECT_EQ(state["state"], "FINISHED") << planner;
    EXPECT_EQ(state["readings"], rep.readings_sent) << planner;
    EXPECT_EQ(state["t"], rep.steps);
    EXPECT_FALSE(state["metrics"].contains("rmse"));  // no ground truth on real water
    EXPECT_EQ(CsvRows(srv.Get("/api/v1/missions/" + rep.mission + "/readings.csv").raw),
              rep.readings_sent);
  }
}

// A client that stops half way and another that continues the same mission (following
// the steps the server recorded) end where one uninterrupted client would.
TEST(FieldMission, AClientStoppedHalfWayIsContinuedByAnother) {
  testing::TestServer srv("field_continue");
  ASSERT_TRUE(srv.server);
  FieldSimOptions first = SimOptions(srv.server->port(), "random", 11, 0);
  first.stop_at_step = 10;
  Result<FieldSimReport> half = RunFieldSim(first);
  ASSERT_TRUE(half.ok()) << half.message();
  EXPECT_FALSE(half.value().finished);
  EXPECT_EQ(half.value().steps, 10);
  EXPECT_EQ(srv.Get("/api/v1/missions/" + half.value().mission).body["t"], 10);
  FieldSimOptions second = SimOptions(srv.server->port(), "random", 11, 0);
  second.mission = half.value().mission;
  Result<FieldSimReport> rest = RunFieldSim(second);
  ASSERT_TRUE(rest.ok()) << rest.message();
  EXPECT_TRUE(rest.value().finished);
  EXPECT_TRUE(rest.value().same_trajectory) << rest.value().first_difference;
  EXPECT_LT(rest.value().max_metric_difference, 1e-6);
  // Another lake (seed) cannot continue it: said, not silently diverged.
  FieldSimOptions other = SimOptions(srv.server->port(), "random", 12, 0);
  other.mission = half.value().mission;
  Result<FieldSimReport> wrong = RunFieldSim(other);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("does not follow this lake"), std::string::npos)
      << wrong.message();
  // Nothing was posted by it: the readings are the two clients' and no more.
  EXPECT_EQ(srv.Get("/api/v1/missions/" + half.value().mission).body["readings"],
            half.value().readings_sent + rest.value().readings_sent);
}

json FieldSpec() {
  return {{"mode", "field"},
          {"planner", "random"},
          {"budget", 20},
          {"vehicles",
           {{{"name", "alpha"}, {"sd", 0.007}, {"start", {{"cell", {46, 28}}}}},
            {{"name", "bravo"}, {"sd", 0.05}, {"start", {{"cell", {46, 31}}}}}}}};
}

// A mission made anywhere (the page, a script) is driven by field-sim: its boats by their
// names, from the starts it was given, for its budget; the lake is the flags' own.
TEST(FieldMission, AMissionMadeAnywhereIsDrivenByFieldSim) {
  testing::TestServer srv("field_adopt");
  ASSERT_TRUE(srv.server);
  const auto created = srv.Post("/api/v1/missions", FieldSpec());
  ASSERT_EQ(created.status, 201) << created.raw;
  const std::string id = created.body["id"];
  FieldSimOptions o = SimOptions(srv.server->port(), "random", 5, 0);
  o.compare = false;
  o.mission = id;
  Result<FieldSimReport> r = RunFieldSim(o);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_TRUE(r.value().finished);
  EXPECT_EQ(r.value().trajectory[0], (std::vector<Cell>{{46, 28}, {46, 31}}));
  const json state = srv.Get("/api/v1/missions/" + id).body;
  EXPECT_EQ(state["state"], "FINISHED");
  const std::string csv = srv.Get("/api/v1/missions/" + id + "/readings.csv").raw;
  EXPECT_NE(csv.find("\nalpha,"), std::string::npos);
  EXPECT_NE(csv.find("\nbravo,"), std::string::npos);
  EXPECT_EQ(csv.find("asv-"), std::string::npos);
  // A simulation is not a field mission: said.
  const auto sim = srv.Post("/api/v1/missions", {{"planner", "random"}});
  o.mission = sim.body["id"];
  Result<FieldSimReport> refused = RunFieldSim(o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("is a simulation: field-sim drives field missions"),
            std::string::npos)
      << refused.message();
}

// A GeoJSON outline uploaded with a mission: a 2 km x 1.5 km rectangle at 100 m cells.
constexpr double kPondLon = -57.30, kPondLat = -25.30, kPondDlon = 0.0199, kPondDlat = 0.0135;
json PondUpload() {
  const double lon0 = kPondLon, lat0 = kPondLat;
  return {{"name", "pond"},
          {"cell_size_m", 100},
          {"geojson",
           {{"type", "Polygon"},
            {"coordinates",
             {{{lon0, lat0},
               {lon0 + kPondDlon, lat0},
               {lon0 + kPondDlon, lat0 + kPondDlat},
               {lon0, lat0 + kPondDlat},
               {lon0, lat0}}}}}}};
}

TEST(FieldMission, BadReadingsAreRefusedItemByItemAndTheRestOfTheBatchIsKept) {
  testing::TestServer srv("field_bad");
  ASSERT_TRUE(srv.server);
  auto created = srv.Post("/api/v1/missions", FieldSpec());
  ASSERT_EQ(created.status, 201) << created.raw;
  const std::string id = created.body["id"];
  const std::string base = "/api/v1/missions/" + id;
  const json good = {{"vehicle", "alpha"}, {"cell", {46, 28}}, {"value", 0.3}, {"time", 0}};
  const json batch = {
      good,
      {{"vehicle", "bravo"}, {"cell", {46, 31}}, {"value", "NaN"}, {"time", 0}},
      {{"vehicle", "bravo"}, {"cell", {46, 31}}, {"value", nullptr}, {"time", 0}},
      {{"vehicle", "bravo"}, {"cell", {46, 31}}, {"value", 1.5}, {"time", 0}},
      {{"vehicle", "bravo"}, {"lon", -50.0}, {"lat", -25.0}, {"value", 0.2}, {"time", 0}},
      {{"vehicle", "bravo"}, {"cell", {0, 0}}, {"value", 0.2}, {"time", 0}},
      {{"vehicle", "bravo"}, {"cell", {99, 3}}, {"value", 0.2}, {"time", 0}},
      {{"vehicle", "zulu"}, {"cell", {46, 31}}, {"value", 0.2}, {"time", 0}},
      // 2^32 + 46: read as an int it would wrap to row 46, a water cell
      {{"vehicle", "bravo"}, {"cell", {4294967342LL, 31}}, {"value", 0.2}, {"time", 0}},
      {{"vehicle", "bravo"}, {"cell", {46, 31}}, {"value", 0.2}, {"time", 1e308}},
      {{"vehicle", "bravo"}, {"cell", {46, 31}}, {"value", 0.2}},
      "not a reading",
      good,  // the same (vehicle, time) again: a duplicate, ignored
      {{"vehicle", "bravo"}, {"cell", {46, 31}}, {"value", 0.2}, {"time", 0}},
  };
  const auto r = srv.Post(base + "/readings", {{"readings", batch}});
  ASSERT_EQ(r.status, 200) << r.raw;
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"accepted", ""},
      {"refused", "value: NaN is not a finite number"},
      {"refused", "value: expected a number"},
      {"refused", "value: 1.5 is outside [0, 1]"},
      {"refused", "off the map: (-50, -25) is outside map ypacarai"},
      {"refused", "on land: cell (0, 0) is not water"},
      {"refused", "off the map: cell (99, 3) is outside the 58 x 38 grid"},
      {"refused", "vehicle: no vehicle \"zulu\" in this mission"},
      {"refused", "cell: expected [row, col] of two integers within the map"},
      {"refused", "is outside [0, now + 1 day]"},
      {"refused", "time: missing"},
      {"refused", "expected an object"},
      {"duplicate", ""},
      {"accepted", ""},
  };
  ASSERT_EQ(r.body["items"].size(), expected.size());
  for (size_t k = 0; k < expected.size(); ++k) {
    const json& item = r.body["items"][k];
    EXPECT_EQ(item["index"], k);
    EXPECT_EQ(item["status"], expected[k].first) << k << ": " << item.dump();
    if (!expected[k].second.empty()) {
      EXPECT_NE(item.value("reason", "").find(expected[k].second), std::string::npos)
          << k << ": " << item.dump();
    }
  }
  EXPECT_EQ(r.body["accepted"], 2);
  EXPECT_EQ(r.body["duplicates"], 1);
  EXPECT_EQ(r.body["refused"], 11);
  EXPECT_EQ(r.body["t"], 0);  // both were start readings: no step yet
  EXPECT_EQ(srv.Get(base).body["readings"], 2);

  // NDJSON: a line that is not JSON (a NaN literal) is refused alone.
  const std::string lines = R"({"vehicle": "alpha", "cell": [44, 28], "value": 0.31, "time": 10})"
                            "\n"
                            R"({"vehicle": "bravo", "cell": [44, 31], "value": NaN, "time": 10})"
                            "\n"
                            R"({"vehicle": "bravo", "cell": [44, 31], "value": 0.25, "time": 11})"
                            "\n";
  const auto nd = testing::TestServer::Wrap(
      srv.client->Post((base + "/readings").c_str(), lines, "application/x-ndjson"));
  ASSERT_EQ(nd.status, 200) << nd.raw;
  EXPECT_EQ(nd.body["accepted"], 2);
  EXPECT_EQ(nd.body["items"][1]["status"], "refused");
  EXPECT_NE(nd.body["items"][1]["reason"].get<std::string>().find("malformed JSON"),
            std::string::npos);
  EXPECT_EQ(nd.body["t"], 1);  // one fleet step: both vehicles moved
  // A reading older than the vehicle's last one is refused; a whole body that is not JSON
  // is a 400 naming the NDJSON way out; a simulation mission takes no readings.
  const auto stale = srv.Post(
      base + "/readings",
      {{"readings", {{{"vehicle", "alpha"}, {"cell", {46, 28}}, {"value", 0.3}, {"time", 5}}}}});
  EXPECT_EQ(stale.body["items"][0]["status"], "refused");
  EXPECT_NE(stale.body["items"][0]["reason"].get<std::string>().find("time order"),
            std::string::npos);
  const auto broken = srv.PostRaw(base + "/readings", R"({"readings": [{"value": NaN}]})");
  EXPECT_EQ(broken.status, 400);
  EXPECT_NE(broken.body["message"].get<std::string>().find("NDJSON"), std::string::npos);
  const auto sim = srv.Post("/api/v1/missions", {{"planner", "random"}});
  EXPECT_EQ(srv.Post("/api/v1/missions/" + sim.body["id"].get<std::string>() + "/readings",
                     {{"readings", json::array()}})
                .status,
            400);  // an empty batch is refused before anything else
  EXPECT_EQ(srv.Post("/api/v1/missions/" + sim.body["id"].get<std::string>() + "/readings",
                     {{"readings", {good}}})
                .status,
            409);

  // The plan: a waypoint per active vehicle, one move away, on water, with lon/lat; a
  // silent vehicle is planned from its last known position; a retired one gets none.
  const json plan = srv.Get(base + "/next").body;
  ASSERT_EQ(plan["vehicles"].size(), 2u);
  EXPECT_EQ(srv.Get(base + "/next").body, plan);  // asked again: the same plan
  for (const json& v : plan["vehicles"]) {
    const json& p = v["position"]["cell"];
    const json& w = v["waypoint"]["cell"];
    EXPECT_LE(std::abs(w[0].get<int>() - p[0].get<int>()), 2);
    EXPECT_LE(std::abs(w[1].get<int>() - p[1].get<int>()), 2);
    EXPECT_TRUE(v["waypoint"].contains("lon"));
    EXPECT_DOUBLE_EQ(v["budget_left"].get<double>(), 20.0 - v["distance"].get<double>());
  }
  EXPECT_EQ(plan["vehicles"][0]["position"]["cell"], json({44, 28}));
  const auto retired = srv.Post(base + "/vehicles/bravo/retire");
  ASSERT_EQ(retired.status, 200) << retired.raw;
  EXPECT_EQ(srv.Post(base + "/vehicles/bravo/retire").status, 409);
  EXPECT_EQ(srv.Post(base + "/vehicles/charlie/retire").status, 404);
  const json after = srv.Get(base + "/next").body;
  EXPECT_TRUE(after["vehicles"][1]["waypoint"].is_null());
  EXPECT_TRUE(after["vehicles"][1]["retired"].get<bool>());
  EXPECT_FALSE(after["vehicles"][0]["waypoint"].is_null());
  const auto late = srv.Post(
      base + "/readings",
      {{"readings", {{{"vehicle", "bravo"}, {"cell", {44, 31}}, {"value", 0.3}, {"time", 20}}}}});
  EXPECT_NE(late.body["items"][0]["reason"].get<std::string>().find("retired"), std::string::npos);

  // Exports: the readings as CSV, the map as GeoJSON cells, the next waypoint as a .plan.
  const auto csv = srv.Get(base + "/readings.csv");
  EXPECT_EQ(csv.raw.substr(0, csv.raw.find('\n')), "vehicle,time,lon,lat,row,col,value,received");
  EXPECT_EQ(CsvRows(csv.raw), 4);
  EXPECT_NE(csv.raw.find("\nalpha,10,,,44,28,0.31"), std::string::npos) << csv.raw;
  const json cells = json::parse(srv.Get(base + "/map.geojson").raw);
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  ASSERT_EQ(cells["features"].size(), map.water_cells().size());
  for (const json& f : cells["features"]) {
    // The square's corners are the cell's: its centre snaps back to the cell.
    const json& ring = f["geometry"]["coordinates"][0];
    ASSERT_EQ(ring.size(), 5u);
    EXPECT_EQ(ring[0], ring[4]);
    const LonLat centre{(ring[0][0].get<double>() + ring[2][0].get<double>()) / 2,
                        (ring[0][1].get<double>() + ring[2][1].get<double>()) / 2};
    const Cell c{f["properties"]["row"].get<int>(), f["properties"]["col"].get<int>()};
    EXPECT_EQ(*map.CellAt(centre), c);
    EXPECT_GE(f["properties"]["std"].get<double>(), 0.0);
  }
  const json qgc = json::parse(srv.Get(base + "/plan?vehicle=0").raw);
  ASSERT_EQ(qgc["mission"]["items"].size(), 1u);
  EXPECT_DOUBLE_EQ(qgc["mission"]["items"][0]["params"][4].get<double>(),
                   after["vehicles"][0]["waypoint"]["lat"].get<double>());
  EXPECT_EQ(srv.Get(base + "/plan?vehicle=1").status, 409);  // retired: no next waypoint
  // The lake is the plan's inclusion fence: maps/ypacarai.geojson's ring, as [lat, lon],
  // not closed.
  const json outline = ReadJsonFile(MapsDirectory() + "/ypacarai.geojson", "map").take();
  const json& ring = outline["features"][0]["geometry"]["coordinates"][0];
  const json& fence = qgc["geoFence"]["polygons"];
  ASSERT_EQ(fence.size(), 1u);
  EXPECT_EQ(fence[0]["inclusion"], true);
  ASSERT_EQ(fence[0]["polygon"].size(), ring.size() - 1);
  for (size_t k = 0; k + 1 < ring.size(); ++k)
    EXPECT_EQ(fence[0]["polygon"][k], json({ring[k][1], ring[k][0]})) << k;
  // Each vehicle's file by its name; the fleet's in one tar that GNU tar reads, the retired
  // one said in its README.
  const auto one = srv.Get(base + "/plan?vehicle=0");
  EXPECT_EQ(one.headers.count("Content-Disposition")
                ? one.headers.find("Content-Disposition")->second
                : "",
            "attachment; filename=\"" + id + "-alpha.plan\"");
  const auto tar = srv.Get(base + "/plans.tar");
  ASSERT_EQ(tar.status, 200);
  const std::string archive = testing::FreshDir("plans_tar") + ".tar";
  std::ofstream(archive, std::ios::binary) << tar.raw;
  auto run = [](const std::string& command) {
    std::string out;
    FILE* pipe = popen(command.c_str(), "r");
    char buffer[4096];
    for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
    EXPECT_EQ(pclose(pipe), 0) << command;
    return out;
  };
  EXPECT_EQ(run("tar -tf " + archive), "alpha.plan\nREADME.txt\n");
  EXPECT_EQ(json::parse(run("tar -xOf " + archive + " alpha.plan")), qgc);
  EXPECT_NE(run("tar -xOf " + archive + " README.txt")
                .find("bravo: vehicle bravo has no next waypoint (retired)"),
            std::string::npos);
  EXPECT_EQ(srv.Get(base + "/frames/1/truth.png").status, 400);
  EXPECT_EQ(srv.Get(base + "/frames/1/mean+trajectories.png").status, 200);
}

TEST(FieldMission, SpecsAreCheckedAndMapsCanBeUploaded) {
  testing::TestServer srv("field_spec");
  ASSERT_TRUE(srv.server);
  auto message = [&](json spec) {
    const auto r = srv.Post("/api/v1/missions", spec);
    EXPECT_EQ(r.status, 400) << spec.dump();
    return r.body.value("message", "");
  };
  json spec = FieldSpec();
  spec.erase("vehicles");
  EXPECT_NE(message(spec).find("vehicles: a field mission needs 1 to 16"), std::string::npos);
  spec = FieldSpec();
  spec["vehicles"][1]["start"] = {{"cell", {0, 0}}};
  EXPECT_NE(message(spec).find("vehicles[1].start: cell (0, 0) is not water"), std::string::npos);
  spec = FieldSpec();
  spec["vehicles"][1]["name"] = "alpha";
  EXPECT_NE(message(spec).find("\"alpha\" is given twice"), std::string::npos);
  spec = FieldSpec();
  spec["vehicles"][1]["start"] = {{"cell", {4294967342LL, 31}}};  // wraps to 46 as an int
  EXPECT_NE(message(spec).find("vehicles[1].start: expected {\"cell\": [row, col]}"),
            std::string::npos);
  spec = FieldSpec();
  spec["map"] = {{"grid", {{0, 0, 0}, {0, 4294967297LL, 0}, {0, 0, 0}}}};  // wraps to 1
  EXPECT_NE(message(spec).find("map.grid: cells must be 0 or 1"), std::string::npos);
  spec = FieldSpec();
  spec["sds"] = {0.1, 0.2};
  EXPECT_NE(message(spec).find("sds: a field mission gives"), std::string::npos);
  spec = FieldSpec();
  spec["map"] = {{"grid", "0,1\n1,1\n"}, {"geojson", json::object()}};
  EXPECT_NE(message(spec).find("either \"geojson\""), std::string::npos);
  const json triangle = {{"type", "Polygon"},
                         {"coordinates", {{{2.0, 41.0}, {2.1, 41.0}, {2.1, 41.1}, {2.0, 41.0}}}}};
  spec["map"] = {{"cell_size_m", 1}, {"geojson", triangle}};  // 8 km x 11 km at 1 m
  EXPECT_NE(message(spec).find("more than 250000: use a coarser cell_size_m"), std::string::npos);
  spec["map"] = {{"grid", {{0, 1}, {1, 1}}}, {"geojson", json::object()}};
  EXPECT_NE(message(spec).find("either \"geojson\""), std::string::npos);

  // A GeoJSON outline rasterized on upload: a 2 km x 1.5 km rectangle at 100 m cells.
  const double lon0 = kPondLon, lat0 = kPondLat, dlon = kPondDlon, dlat = kPondDlat;
  spec = FieldSpec();
  spec["map"] = PondUpload();
  spec["vehicles"] = {{{"name", "alpha"},
                       {"sd", 0.01},
                       {"start", {{"lon", lon0 + dlon / 2}, {"lat", lat0 + dlat / 2}}}}};
  const auto pond = srv.Post("/api/v1/missions", spec);
  ASSERT_EQ(pond.status, 201) << pond.raw;
  EXPECT_EQ(pond.body["map"]["name"], "pond");
  EXPECT_GE(pond.body["map"]["rows"].get<int>(), 15);  // 1.5 km / 100 m, plus the margin
  const std::string base = "/api/v1/missions/" + pond.body["id"].get<std::string>();
  const auto r = srv.Post(base + "/readings", {{"readings",
                                                {{{"vehicle", "alpha"},
                                                  {"lon", lon0 + 0.005},
                                                  {"lat", lat0 + 0.005},
                                                  {"value", 0.4},
                                                  {"time", 1}},
                                                 {{"vehicle", "alpha"},
                                                  {"lon", lon0 - 0.01},
                                                  {"lat", lat0 + 0.005},
                                                  {"value", 0.4},
                                                  {"time", 2}}}}});
  ASSERT_EQ(r.status, 200) << r.raw;
  EXPECT_EQ(r.body["items"][0]["status"], "accepted");
  EXPECT_EQ(r.body["items"][1]["status"], "refused");  // west of the outline: land or off it
  EXPECT_EQ(srv.Get(base + "/next").status, 200);
  // Readings in the sensor's unit: the GP sees (value - low) / (high - low); the SDs are
  // in the same unit; the exported map is in both.
  spec = FieldSpec();
  spec["value_range"] = {{"low", 0}, {"high", 50}, {"unit", "mg/L"}};
  spec["vehicles"][0]["sd"] = 60;
  EXPECT_NE(message(spec).find("vehicles[0].sd: 60 is more than the value range's span"),
            std::string::npos);
  spec["vehicles"][0]["sd"] = 0.5;
  EXPECT_NE(message(spec).find("vehicles[1].sd: 0.001 is outside [0.005, 0.5] (the SD over the "
                               "value range's span)"),
            std::string::npos);
  spec["vehicles"][1]["sd"] = 2.5;
  const auto units = srv.Post("/api/v1/missions", spec);
  ASSERT_EQ(units.status, 201) << units.raw;
  EXPECT_DOUBLE_EQ(units.body["agents"][0]["sd"].get<double>(), 0.01);  // 0.5 / 50
  const std::string ubase = "/api/v1/missions/" + units.body["id"].get<std::string>();
  const auto in_units =
      srv.Post(ubase + "/readings",
               {{"readings",
                 {{{"vehicle", "alpha"}, {"cell", {46, 28}}, {"value", 25}, {"time", 0}},
                  {{"vehicle", "bravo"}, {"cell", {46, 31}}, {"value", 60}, {"time", 0}}}}});
  EXPECT_EQ(in_units.body["items"][0]["status"], "accepted");
  EXPECT_NE(in_units.body["items"][1]["reason"].get<std::string>().find(
                "value: 60 is outside [0, 50] mg/L"),
            std::string::npos);
  EXPECT_NE(srv.Get(ubase + "/readings.csv").raw.find("\nalpha,0,,,46,28,25,"), std::string::npos);
  const json ucells = json::parse(srv.Get(ubase + "/map.geojson").raw);
  for (const json& f : ucells["features"]) {
    const json& p = f["properties"];
    ASSERT_NEAR(p["mean_value"].get<double>(), 50 * p["mean"].get<double>(), 1e-9);
    ASSERT_NEAR(p["std_value"].get<double>(), 50 * p["std"].get<double>(), 1e-9);
    ASSERT_EQ(p["unit"], "mg/L");
  }
  // The cell the reading was taken in holds about its normalized value, 25 / 50.
  for (const json& f : ucells["features"])
    if (f["properties"]["row"] == 46 && f["properties"]["col"] == 28) {
      EXPECT_NEAR(f["properties"]["mean"].get<double>(), 0.5, 0.05);
    }

  // A grid with its georeference, restarted from the database: the same map.
  spec = FieldSpec();
  spec["map"] = {
      {"name", "tank"},
      {"grid", {{0, 0, 0, 0}, {0, 1, 1, 0}, {0, 1, 1, 0}, {0, 0, 0, 0}}},
      {"georeference", {{"origin_lon", 2.0}, {"origin_lat", 41.0}, {"cell_size_m", 10}}}};
  spec["vehicles"] = {{{"name", "alpha"}, {"sd", 0.01}, {"start", {{"cell", {1, 1}}}}}};
  const auto tank = srv.Post("/api/v1/missions", spec);
  ASSERT_EQ(tank.status, 201) << tank.raw;
  EXPECT_EQ(tank.body["map"]["rows"], 4);
}

// The default ddqn is map-agnostic: it plans on an outline uploaded for the mission, a map
// no policy was trained on, with the same answers as any planner (a waypoint per vehicle).
TEST(FieldMission, TheDefaultDdqnPlansOnAnUploadedLake) {
  testing::TestServer srv("field_ddqn_upload");
  ASSERT_TRUE(srv.server);
  const double lon0 = 2.00, lat0 = 41.00, dlon = 0.030, dlat = 0.016;  // about 2.5 x 1.8 km
  json spec = FieldSpec();
  spec["planner"] = "ddqn";
  spec["map"] = {{"name", "reservoir"},
                 {"cell_size_m", 100},
                 {"geojson",
                  {{"type", "Polygon"},
                   {"coordinates",
                    {{{lon0, lat0},
                      {lon0 + dlon, lat0},
                      {lon0 + dlon, lat0 + dlat},
                      {lon0 + dlon / 2, lat0 + dlat / 2},  // a notch: not a rectangle
                      {lon0, lat0 + dlat},
                      {lon0, lat0}}}}}}};
  spec["vehicles"] = {
      {{"name", "alpha"}, {"sd", 0.01}, {"start", {{"lon", lon0 + 0.004}, {"lat", lat0 + 0.003}}}},
      {{"name", "bravo"}, {"sd", 0.2}, {"start", {{"lon", lon0 + 0.026}, {"lat", lat0 + 0.003}}}}};
  const auto created = srv.Post("/api/v1/missions", spec);
  ASSERT_EQ(created.status, 201) << created.raw;
  const std::string base = "/api/v1/missions/" + created.body["id"].get<std::string>();
  const auto r = srv.Post(base + "/readings", {{"readings",
                                                {{{"vehicle", "alpha"},
                                                  {"lon", lon0 + 0.004},
                                                  {"lat", lat0 + 0.003},
                                                  {"value", 0.4},
                                                  {"time", 0}},
                                                 {{"vehicle", "bravo"},
                                                  {"lon", lon0 + 0.026},
                                                  {"lat", lat0 + 0.003},
                                                  {"value", 0.1},
                                                  {"time", 0}}}}});
  ASSERT_EQ(r.status, 200) << r.raw;
  const auto next = srv.Get(base + "/next");
  ASSERT_EQ(next.status, 200) << next.raw;
  ASSERT_EQ(next.body["vehicles"].size(), 2u) << next.raw;
  for (const json& v : next.body["vehicles"]) EXPECT_TRUE(v["waypoint"].is_object()) << next.raw;
  // The list names the uploaded map and links the record; it does not carry the outline.
  const auto list = srv.Get("/api/v1/missions");
  ASSERT_EQ(list.status, 200);
  const json& item = list.body["items"][0];
  EXPECT_EQ(item["spec"]["map"], "reservoir");
  EXPECT_EQ(item["spec"]["map_upload"]["href"], base);
  EXPECT_EQ(list.raw.find("coordinates"), std::string::npos);
  EXPECT_TRUE(srv.Get(base).body["spec"]["map"].contains("geojson"));  // the record keeps it
}

// Every step keeps its maps, so a field mission's steps are capped by memory: on a map of
// 150 x 150 cells, 256 MiB / (3 floats x 22 500 cells) = 994 steps; readings beyond are
// refused, never half taken.
TEST(FieldMission, StepsAreCappedByMemoryAndTheRestIsRefused) {
  testing::TestServer srv("field_cap");
  ASSERT_TRUE(srv.server);
  json grid = json::array();
  for (int r = 0; r < 150; ++r) {
    json row = json::array();
    for (int c = 0; c < 150; ++c) row.push_back(r >= 25 && r < 125 && c >= 25 && c < 125 ? 1 : 0);
    grid.push_back(row);
  }
  json spec = {{"mode", "field"},
               {"planner", "random"},
               {"budget", 5000},
               {"map", {{"name", "big"}, {"grid", grid}}},
               {"vehicles", {{{"name", "alpha"}, {"sd", 0.01}, {"start", {{"cell", {60, 60}}}}}}}};
  const auto created = srv.Post("/api/v1/missions", spec);
  ASSERT_EQ(created.status, 201) << created.raw;
  // The vehicle goes back and forth between two cells: one step per reading.
  json readings = json::array();
  for (int k = 0; k < 1005; ++k)
    readings.push_back(
        {{"vehicle", "alpha"}, {"cell", {60, 60 + k % 2}}, {"value", 0.2}, {"time", k}});
  const auto r = srv.Post("/api/v1/missions/" + created.body["id"].get<std::string>() + "/readings",
                          {{"readings", readings}});
  ASSERT_EQ(r.status, 200) << r.raw.substr(0, 300);
  EXPECT_EQ(r.body["accepted"], 994);  // the start reading and 993 steps: 994 records
  EXPECT_EQ(r.body["t"], 993);
  EXPECT_EQ(r.body["items"][993]["status"], "accepted");
  EXPECT_EQ(r.body["items"][994]["status"], "refused");
  EXPECT_NE(r.body["items"][1004]["reason"].get<std::string>().find("most steps (994)"),
            std::string::npos);
}

TEST(FieldMission, KillNineMidMissionThenRestartLosesNoReadingAndTheMissionGoesOn) {
  const std::string dir = testing::FreshDir("field_kill");
  const int port = FreeLoopbackPort().value();
  testing::Child first = testing::StartServe(dir, port);
  ASSERT_EQ(first.port, port) << "server did not start";
  FieldSimOptions o = SimOptions(port, "ddqn", 7, 1);
  o.retry_seconds = 60;
  Result<FieldSimReport> report = Status::InvalidArgument("not run");
  std::thread drive([&] { report = RunFieldSim(o); });
  // Whatever fails below, the client finishes (or gives up) and no server is left behind.
  struct Cleanup {
    std::thread& drive;
    std::vector<pid_t> pids;
    ~Cleanup() {
      for (pid_t p : pids) ::kill(p, SIGKILL);
      if (drive.joinable()) drive.join();
      for (pid_t p : pids) ::waitpid(p, nullptr, 0);
    }
  } cleanup{drive, {first.pid}};
  // Kill the server once the mission is well under way.
  json before = json::object();
  for (int i = 0; i < 600 && before.value("t", 0) < 12; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    httplib::Client c("127.0.0.1", port);
    auto list = c.Get("/api/v1/missions");
    if (!list || list->status != 200) continue;
    const json items = json::parse(list->body)["items"];
    if (!items.empty()) before = items[0];
  }
  ASSERT_GE(before.value("t", 0), 12) << before.dump();
  ASSERT_EQ(::kill(first.pid, SIGKILL), 0);
  ::waitpid(first.pid, nullptr, 0);
  cleanup.pids.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the client is retrying
  testing::Child second = testing::StartServe(dir, port);
  cleanup.pids.push_back(second.pid);
  ASSERT_EQ(second.port, port) << "server did not restart";
  drive.join();
  ASSERT_TRUE(report.ok()) << report.message();
  const FieldSimReport& rep = report.value();
  EXPECT_GT(rep.retries, 0);  // the client did ride through the restart
  EXPECT_TRUE(rep.same_trajectory) << rep.first_difference;
  EXPECT_LT(rep.max_metric_difference, 1e-6);
  httplib::Client c("127.0.0.1", port);
  const json state = json::parse(c.Get(("/api/v1/missions/" + rep.mission).c_str())->body);
  EXPECT_EQ(state["state"], "FINISHED");
  EXPECT_EQ(state["readings"], rep.readings_sent);  // every reading sent is there
  EXPECT_EQ(CsvRows(c.Get(("/api/v1/missions/" + rep.mission + "/readings.csv").c_str())->body),
            rep.readings_sent);
  std::filesystem::remove_all(dir);
  std::filesystem::remove(dir + ".out");
}

// A boat that samples several times before moving on: its readings in a row at one cell
// are one step (not one step each), with their mean as the reading.
TEST(FieldMission, ReadingsInARowAtOneCellAreOneStep) {
  testing::TestServer srv("field_merge");
  ASSERT_TRUE(srv.server);
  const auto created = srv.Post("/api/v1/missions", FieldSpec());
  ASSERT_EQ(created.status, 201) << created.raw;
  const std::string base = "/api/v1/missions/" + created.body["id"].get<std::string>();
  auto reading = [](const char* vehicle, int row, int col, double value, double time) {
    return json{{"vehicle", vehicle}, {"cell", {row, col}}, {"value", value}, {"time", time}};
  };
  // Three start readings of alpha at its start cell: one start reading.
  auto r = srv.Post(base + "/readings",
                    {{"readings",
                      {reading("alpha", 46, 28, 0.1, 0), reading("alpha", 46, 28, 0.2, 1),
                       reading("alpha", 46, 28, 0.3, 2), reading("bravo", 46, 31, 0.2, 0)}}});
  ASSERT_EQ(r.status, 200) << r.raw;
  EXPECT_EQ(r.body["accepted"], 4);
  EXPECT_EQ(r.body["t"], 0);
  // alpha: 3 readings at (44, 28), then (42, 28), then (44, 28) again; bravo one: 3 steps.
  r = srv.Post(base + "/readings",
               {{"readings",
                 {reading("alpha", 44, 28, 0.2, 3), reading("alpha", 44, 28, 0.4, 4),
                  reading("alpha", 44, 28, 0.6, 5), reading("bravo", 44, 31, 0.5, 3),
                  reading("alpha", 42, 28, 0.5, 6), reading("alpha", 44, 28, 0.5, 7)}}});
  ASSERT_EQ(r.status, 200) << r.raw;
  EXPECT_EQ(r.body["accepted"], 6);
  EXPECT_EQ(r.body["t"], 3);
  const json steps = srv.Get(base + "/steps").body["items"];
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(steps[1]["positions"][0], json({44, 28}));
  EXPECT_EQ(steps[2]["positions"][0], json({42, 28}));
  EXPECT_EQ(steps[3]["positions"][0], json({44, 28}));
  // Every reading is kept for the export, and counted in the GP's readings.
  EXPECT_EQ(CsvRows(srv.Get(base + "/readings.csv").raw), 10);
  EXPECT_EQ(srv.Get(base).body["readings"], 10);
}

// Routes: every vehicle's next H moves, the first its next waypoint, each a legal move
// (water, one action of the movement length away) on the mission rolled forward; asking
// for a route changes neither the plan nor the mission, and the .plan carries it. Walked
// over a whole mission of each planner, the boats following their waypoints.
TEST(FieldMission, RoutesOfHMovesAreLegalForAWholeMissionOfEveryPlanner) {
  testing::TestServer srv("field_routes");
  ASSERT_TRUE(srv.server);
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  for (const char* planner : {"random", "lawnmower", "pso", "ddqn"}) {
    json spec = FieldSpec();
    spec["planner"] = planner;
    spec["budget"] = 24;
    const auto created = srv.Post("/api/v1/missions", spec);
    ASSERT_EQ(created.status, 201) << created.raw;
    const std::string base = "/api/v1/missions/" + created.body["id"].get<std::string>();
    double time = 0;
    json positions = {{46, 28}, {46, 31}};
    int routes = 0;
    for (int step = 0; step < 40; ++step) {
      json batch = json::array();
      for (int v = 0; v < 2; ++v)
        batch.push_back({{"vehicle", v == 0 ? "alpha" : "bravo"},
                         {"cell", positions[v]},
                         {"value", 0.3 + 0.1 * v},
                         {"time", time}});
      time += 1;
      ASSERT_EQ(srv.Post(base + "/readings", {{"readings", batch}}).status, 200);
      const json route = srv.Get(base + "/next?horizon=5").body;
      if (route["done"].get<bool>()) break;
      EXPECT_EQ(route["horizon"], 5);
      EXPECT_EQ(srv.Get(base + "/next?horizon=5").body, route) << "asked again: the same";
      const json next = srv.Get(base + "/next").body;
      EXPECT_EQ(next["revision"], route["revision"]) << "a route changes nothing";
      for (int v = 0; v < 2; ++v) {
        const json& moves = route["vehicles"][v]["route"];
        EXPECT_EQ(next["vehicles"][v]["waypoint"], route["vehicles"][v]["waypoint"]);
        if (route["vehicles"][v]["waypoint"].is_null()) {
          EXPECT_TRUE(moves.empty());  // done: no route
          continue;
        }
        ASSERT_EQ(next["vehicles"][v]["route"].size(), 1u);
        ASSERT_GE(moves.size(), 1u) << planner;
        ASSERT_LE(moves.size(), 5u);
        EXPECT_EQ(moves[0]["cell"], route["vehicles"][v]["waypoint"]["cell"]);
        Cell at{route["vehicles"][v]["position"]["cell"][0].get<int>(),
                route["vehicles"][v]["position"]["cell"][1].get<int>()};
        for (const json& m : moves) {
          const Cell to{m["cell"][0].get<int>(), m["cell"][1].get<int>()};
          EXPECT_EQ(ActionDestination(at, m["action"].get<int>(), 2), to)
              << planner << " step " << step << ": " << m.dump();
          EXPECT_TRUE(map.IsWater(to)) << planner << ": a move onto land " << m.dump();
          EXPECT_TRUE(m.contains("lon") && m.contains("lat"));
          at = to;
        }
        // A route shorter than asked ends where the budget does (a move: 2 cells, or 2
        // sqrt(2) diagonally).
        if (moves.size() < 5) {
          EXPECT_GT(route["vehicles"][v]["distance"].get<double>() +
                        2.0 * std::sqrt(2.0) * (moves.size() + 1),
                    24.0 - 1e-9);
        }
        routes += moves.size() > 1;
        if (v == 0) {
          // The .plan carries the whole route, waypoint by waypoint.
          const json qgc = json::parse(srv.Get(base + "/plan?vehicle=0&horizon=5").raw);
          ASSERT_EQ(qgc["mission"]["items"].size(), moves.size());
          for (size_t k = 0; k < moves.size(); ++k)
            EXPECT_DOUBLE_EQ(qgc["mission"]["items"][k]["params"][4].get<double>(),
                             moves[k]["lat"].get<double>());
        }
        positions[v] = route["vehicles"][v]["waypoint"]["cell"];
      }
    }
    EXPECT_GT(routes, 4) << planner << ": routes longer than one move";
    EXPECT_TRUE(srv.Get(base + "/next").body["done"].get<bool>()) << planner;
  }
  testing::ExpectError(srv.Get("/api/v1/missions/m-0000000000000000/next?horizon=0"), 400,
                       "invalid_parameter");
}

// Before a field mission is made: the map it would get (a built-in one, or an outline
// rasterized exactly as the mission will rasterize it), and the starts a crew clicks,
// snapped to their cells or refused in words.
TEST(FieldMission, AMapIsPreviewedAndClickedStartsSnapToWaterOrAreRefusedInWords) {
  testing::TestServer srv("field_preview");
  ASSERT_TRUE(srv.server);
  const GridMap ypacarai = LoadBuiltinMap("ypacarai").take();
  const LonLat water = *ypacarai.CellCenter({46, 28}), land = *ypacarai.CellCenter({0, 0});
  auto r = srv.Post("/api/v1/maps/preview",
                    {{"map", "ypacarai"},
                     {"points", {{water.lon, water.lat}, {land.lon, land.lat}, {10.0, 10.0}}}});
  ASSERT_EQ(r.status, 200) << r.raw;
  EXPECT_EQ(r.body["rows"], 58);
  EXPECT_EQ(r.body["cols"], 38);
  EXPECT_EQ(r.body["water_cells"], ypacarai.water_cells().size());
  EXPECT_EQ(r.body["cells"]["features"].size(), ypacarai.water_cells().size());
  EXPECT_EQ(r.body["points"][0]["cell"], json({46, 28}));
  EXPECT_TRUE(r.body["points"][0]["water"].get<bool>());
  EXPECT_FALSE(r.body["points"][0].contains("problem"));
  EXPECT_NEAR(r.body["points"][0]["centre"][0].get<double>(), water.lon, 1e-12);
  EXPECT_EQ(r.body["points"][1]["problem"], "on land: cell (0, 0) is not water; click on the lake");
  EXPECT_EQ(r.body["points"][2]["problem"], "off the map: the point is outside map ypacarai");
  // An outline: the preview's grid is the mission's.
  const double lon0 = kPondLon, lat0 = kPondLat, dlon = kPondDlon, dlat = kPondDlat;
  const json outline = PondUpload();
  r = srv.Post("/api/v1/maps/preview",
               {{"map", outline}, {"points", {{lon0 + dlon / 2, lat0 + dlat / 2}}}});
  ASSERT_EQ(r.status, 200) << r.raw;
  EXPECT_DOUBLE_EQ(r.body["georeference"]["cell_size_m"].get<double>(), 100.0);
  EXPECT_GT(r.body["water_cells"].get<int>(), 200);
  EXPECT_TRUE(r.body["points"][0]["water"].get<bool>());
  json spec = FieldSpec();
  spec["map"] = outline;
  spec["vehicles"] = {
      {{"name", "alpha"}, {"sd", 0.01}, {"start", {{"cell", r.body["points"][0]["cell"]}}}}};
  const auto created = srv.Post("/api/v1/missions", spec);
  ASSERT_EQ(created.status, 201) << created.raw;
  const json cells = json::parse(
      srv.Get("/api/v1/missions/" + created.body["id"].get<std::string>() + "/map.geojson").raw);
  EXPECT_EQ(cells["features"].size(), r.body["water_cells"].get<size_t>());
  // Bad bodies, in words.
  testing::ExpectError(srv.Post("/api/v1/maps/preview", {{"map", 5}}), 400, "invalid_parameter");
  testing::ExpectError(srv.Post("/api/v1/maps/preview", {{"map", "atlantis"}}), 404, "not_found");
  const auto bad = srv.Post("/api/v1/maps/preview", {{"map", "ypacarai"}, {"points", {{1}}}});
  testing::ExpectError(bad, 400, "invalid_parameter");
  EXPECT_NE(bad.raw.find("points[0]: expected [lon, lat]"), std::string::npos) << bad.raw;
}

// A vehicle added to a mission under way: refused in words where its name, start or SD
// cannot be; once in, it is at its start in the step it joined at (and in no step before),
// planned, takes readings, has its own .plan and track, and a restarted server replays it.
TEST(FieldMission, AVehicleAddedUnderWayIsPlannedReportsAndSurvivesARestart) {
  testing::TestServer srv("field_add");
  ASSERT_TRUE(srv.server);
  const auto created = srv.Post("/api/v1/missions", FieldSpec());
  ASSERT_EQ(created.status, 201) << created.raw;
  const std::string id = created.body["id"];
  const std::string base = "/api/v1/missions/" + id;
  auto reading = [](const char* vehicle, int row, int col, double value, double time) {
    return json{{"vehicle", vehicle}, {"cell", {row, col}}, {"value", value}, {"time", time}};
  };
  auto r = srv.Post(base + "/readings",
                    {{"readings",
                      {reading("alpha", 46, 28, 0.1, 0), reading("bravo", 46, 31, 0.2, 0),
                       reading("alpha", 44, 28, 0.3, 1), reading("bravo", 44, 31, 0.4, 1),
                       reading("alpha", 42, 28, 0.3, 2)}}});
  ASSERT_EQ(r.status, 200) << r.raw;
  ASSERT_EQ(r.body["t"], 2);
  const GridMap lake = LoadBuiltinMap("ypacarai").take();
  Cell free{-1, -1}, land{-1, -1};
  for (int c = 33; c < lake.cols() && free.row < 0; ++c)
    if (lake.IsWater({44, c})) free = {44, c};
  for (int c = 0; c < lake.cols() && land.row < 0; ++c)
    if (!lake.IsWater({44, c})) land = {44, c};
  ASSERT_GE(free.row, 0);
  ASSERT_GE(land.row, 0);
  auto vehicle = [](const std::string& name, double sd, const Cell& start) {
    return json{{"name", name}, {"sd", sd}, {"start", {{"cell", {start.row, start.col}}}}};
  };
  struct Refusal {
    json body;
    int status;
    const char* words;
  };
  for (const Refusal& bad : std::vector<Refusal>{
           {vehicle("alpha", 0.02, free), 409, "vehicle.name: the mission has a vehicle \"alpha\""},
           {vehicle("charlie", 0.02, land), 400, "vehicle.start: cell (44, "},
           {vehicle("charlie", 0.02, {42, 28}), 409, "is where vehicle alpha is"},
           {vehicle("charlie", 5.0, free), 400,
            "vehicle.sd: 5 is more than the value range's span (1)"},
           {vehicle("charlie", 0.9, free), 400, "vehicle.sd: 0.9 is outside"},
           {json{{"name", "charlie"}, {"start", {{"cell", {44, 34}}}}}, 400,
            "vehicle.sd: expected"},
           {json{{"name", "charlie"}, {"sd", 0.02}, {"start", {{"cell", {44, 34}}}}, {"speed", 2}},
            400, "speed"}}) {
    const auto refused = srv.Post(base + "/vehicles", bad.body);
    EXPECT_EQ(refused.status, bad.status) << refused.raw;
    EXPECT_NE(refused.body.value("message", "").find(bad.words), std::string::npos)
        << bad.words << " in " << refused.raw;
  }
  const json steps_before = srv.Get(base + "/steps").body["items"];
  const auto added = srv.Post(base + "/vehicles", vehicle("charlie", 0.02, free));
  ASSERT_EQ(added.status, 201) << added.raw;
  ASSERT_EQ(added.body["agents"].size(), 3u);
  const json charlie = added.body["agents"][2];
  EXPECT_EQ(charlie["name"], "charlie");
  EXPECT_EQ(charlie["joined_at"], 2);
  EXPECT_EQ(charlie["position"], json({free.row, free.col}));
  EXPECT_TRUE(charlie["active"].get<bool>());
  EXPECT_EQ(added.body["agents"][0]["joined_at"], 0);
  // The steps before it joined are as they were; the one it joined at has it at its start.
  json steps = srv.Get(base + "/steps").body["items"];
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0], steps_before[0]);
  EXPECT_EQ(steps[1], steps_before[1]);
  EXPECT_EQ(steps[1]["positions"].size(), 2u);
  ASSERT_EQ(steps[2]["positions"].size(), 3u);
  EXPECT_EQ(steps[2]["positions"][2], json({free.row, free.col}));
  EXPECT_EQ(steps[2]["positions"][0], steps_before[2]["positions"][0]);
  // Planned with the others, then it reports like them.
  const json plan = srv.Get(base + "/next").body;
  ASSERT_EQ(plan["vehicles"].size(), 3u) << plan.dump();
  ASSERT_TRUE(plan["vehicles"][2]["waypoint"].is_object()) << plan.dump();
  const json to = plan["vehicles"][2]["waypoint"]["cell"];
  EXPECT_EQ(srv.Get(base + "/plan?vehicle=2").status, 200);
  r = srv.Post(base + "/readings",
               {{"readings",
                 {reading("charlie", free.row, free.col, 0.6, 10),
                  reading("charlie", to[0].get<int>(), to[1].get<int>(), 0.7, 11),
                  reading("alpha", 40, 28, 0.2, 3)}}});
  ASSERT_EQ(r.status, 200) << r.raw;
  EXPECT_EQ(r.body["accepted"], 3) << r.raw;
  steps = srv.Get(base + "/steps").body["items"];
  ASSERT_EQ(steps.size(), 5u);
  EXPECT_EQ(steps[3]["readings"][2], 0.6);  // at its start: a step of no distance
  EXPECT_EQ(steps[4]["positions"][2], to);
  EXPECT_GT(steps[4]["distances"][2].get<double>(), 0.0);
  const json tracks = srv.Get(base + "/trajectories.geojson").body;
  ASSERT_EQ(tracks["features"].size(), 3u);
  EXPECT_EQ(tracks["features"][2]["properties"]["from_step"], 2);
  EXPECT_EQ(tracks["features"][2]["geometry"]["coordinates"].size(), 3u);  // steps 2 to 4
  EXPECT_EQ(tracks["features"][0]["geometry"]["coordinates"].size(), 5u);
  for (int t : {1, 2, 4})
    EXPECT_EQ(srv.Get(base + "/frames/" + std::to_string(t) + "/trajectories.png").status, 200);
  // A restarted server replays the log, the vehicle's joining with it.
  const json state_before = srv.Get(base).body;
  srv.server.reset();
  srv.server = ApiServer::Start(srv.options).take();
  srv.client = std::make_unique<httplib::Client>("127.0.0.1", srv.server->port());
  const json state_after = srv.Get(base).body;
  EXPECT_EQ(state_after["agents"], state_before["agents"]);
  EXPECT_EQ(srv.Get(base + "/steps").body["items"], steps);
  // A finished mission takes no new vehicle.
  for (const char* name : {"alpha", "bravo", "charlie"})
    ASSERT_EQ(srv.Post(base + "/vehicles/" + std::string(name) + "/retire").status, 200);
  const auto late = srv.Post(base + "/vehicles", vehicle("delta", 0.02, {46, 28}));
  EXPECT_EQ(late.status, 409) << late.raw;
  EXPECT_NE(late.body.value("message", "").find("finished"), std::string::npos) << late.raw;
}

// A field mission keeps every reading: two sensors' readings of one cell are fused by
// precision (the default for field missions), so the map there is surer than with either
// alone; the reference's rule (asked for in the config) keeps only the better one.
TEST(FieldMission, TwoSensorsAtOneCellKnowItBetterThanEitherAlone) {
  testing::TestServer srv("field_fused");
  ASSERT_TRUE(srv.server);
  auto std_at = [&](const json& config, int row, int col) {
    json spec = FieldSpec();
    spec["config"] = config;
    const auto created = srv.Post("/api/v1/missions", spec);
    EXPECT_EQ(created.status, 201) << created.raw;
    const std::string base = "/api/v1/missions/" + created.body["id"].get<std::string>();
    auto reading = [](const char* vehicle, int r, int c, double value, double time) {
      return json{{"vehicle", vehicle}, {"cell", {r, c}}, {"value", value}, {"time", time}};
    };
    // alpha reads (46, 28) at its start; bravo comes there a step later.
    const auto r =
        srv.Post(base + "/readings",
                 {{"readings",
                   {reading("alpha", 46, 28, 0.4, 0), reading("bravo", 46, 31, 0.2, 0),
                    reading("alpha", 44, 28, 0.3, 1), reading("bravo", 46, 28, 0.5, 1)}}});
    EXPECT_EQ(r.status, 200) << r.raw;
    const json cells = srv.Get(base + "/map.geojson?step=1").body;
    for (const json& f : cells["features"])
      if (f["properties"]["row"] == row && f["properties"]["col"] == col)
        return f["properties"]["std"].get<double>();
    ADD_FAILURE() << "no cell (" << row << ", " << col << ")";
    return -1.0;
  };
  const json fixed = {{"gp", {{"fit", "fixed"}}}};
  json reference = fixed;
  reference["gp"]["sample_rule"] = "lowest_variance";
  const double fused = std_at(fixed, 46, 28), better_alone = std_at(reference, 46, 28);
  std::printf("std at the cell both read: %.6f fused, %.6f the better sensor alone\n", fused,
              better_alone);
  EXPECT_GT(fused, 0.0);
  EXPECT_LT(fused, better_alone);
}

// A boat's k readings in a row at one cell make one step with their mean, weighed as all of
// them: the cell's posterior std equals that of one reading by a sensor of SD / sqrt(k)
// (k = 4: SD 0.05 read four times is SD 0.025 read once).
TEST(FieldMission, ReadingsInARowAtOneCellWeighAsAllOfThem) {
  testing::TestServer srv("field_in_a_row");
  ASSERT_TRUE(srv.server);
  auto std_at_start = [&](double sd, int readings) {
    json spec = FieldSpec();
    spec["config"] = {{"gp", {{"fit", "fixed"}}}};
    spec["vehicles"][1]["sd"] = sd;
    const auto created = srv.Post("/api/v1/missions", spec);
    EXPECT_EQ(created.status, 201) << created.raw;
    const std::string base = "/api/v1/missions/" + created.body["id"].get<std::string>();
    json batch = json::array();
    for (int k = 0; k < readings; ++k)
      batch.push_back({{"vehicle", "bravo"}, {"cell", {46, 31}}, {"value", 0.3}, {"time", k}});
    const auto r = srv.Post(base + "/readings", {{"readings", batch}});
    EXPECT_EQ(r.status, 200) << r.raw;
    EXPECT_EQ(r.body["accepted"], readings) << r.raw;
    const json cells = srv.Get(base + "/map.geojson?step=0").body;
    for (const json& f : cells["features"])
      if (f["properties"]["row"] == 46 && f["properties"]["col"] == 31)
        return f["properties"]["std"].get<double>();
    ADD_FAILURE() << "no cell (46, 31)";
    return -1.0;
  };
  const double four = std_at_start(0.05, 4), once = std_at_start(0.05, 1),
               better = std_at_start(0.025, 1);
  std::printf("std at the start: %.6f read four times, %.6f once, %.6f by SD / 2 once\n", four,
              once, better);
  EXPECT_LT(four, once);
  EXPECT_NEAR(four, better, 1e-9);
}

}  // namespace
}  // namespace lakewatch
