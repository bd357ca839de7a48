#include "cli/mission_command.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "server/cli/command_run.h"

namespace lakewatch {
namespace {

using testing::CommandRun;

CommandRun Mission(std::vector<const char*> args) {
  return testing::Call(MissionCommand, "mission", std::move(args));
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("lakewatch_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(MissionCommand, PrintsEveryStepAndASummary) {
  const CommandRun r =
      Mission({"--map", "ypacarai", "--sds", "0.007,0.020,0.056,0.091", "--seed", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("mission: map ypacarai (58x38"), std::string::npos);
  EXPECT_NE(r.out.find("\n   0       4"), std::string::npos) << r.out;  // step 0, 4 active
  EXPECT_NE(r.out.find("summary: "), std::string::npos);
  EXPECT_NE(r.out.find("RMSE 33/66/100%"), std::string::npos);
}

TEST(MissionCommand, DdqnWithoutPolicyUsesTheBundledOne) {
  const CommandRun r = Mission({"--planner", "ddqn", "--seed", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("summary: "), std::string::npos);
  // The bundled network is map-agnostic: A Coruna and a generated lake work too.
  for (const char* map : {"acoruna", "holdout-pond"}) {
    const CommandRun other = Mission({"--planner", "ddqn", "--map", map, "--quiet"});
    EXPECT_EQ(other.code, 0) << map << ": " << other.err;
  }
  // The Ypacarai specialist takes only its 58 x 38 grid: another size is refused in words.
  const std::string specialist =
      std::string(LAKEWATCH_SOURCE_DIR) + "/policies/ddqn-ypacarai/policy.pt";
  const CommandRun other =
      Mission({"--planner", "ddqn", "--policy", specialist.c_str(), "--map", "acoruna"});
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("trained for maps of 58x38 cells"), std::string::npos) << other.err;
}

TEST(MissionCommand, JsonHoldsTheWholeEpisode) {
  const std::string path = TempPath("episode.json");
  const CommandRun r = Mission({"--seed", "4", "--json", path.c_str(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::filesystem::remove(path);
  for (const char* key : {"config", "map", "steps", "final", "ground_truth", "sds"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["config"]["seed"], 4);
  EXPECT_EQ(j["config"]["fleet"]["budget"], 100.0);
  const nlohmann::json& steps = j["steps"];
  ASSERT_GE(steps.size(), 37u);
  for (size_t t = 0; t < steps.size(); ++t) {
    EXPECT_EQ(steps[t]["t"], t);
    EXPECT_EQ(steps[t]["positions"].size(), 4u);
    for (const char* key : {"mse", "rmse", "wrmse_peaks", "r2"})
      EXPECT_TRUE(steps[t]["metrics"][key].is_number());
  }
  EXPECT_TRUE(steps[0]["actions"][0].is_null());
  EXPECT_TRUE(steps[1]["actions"][0].is_number_integer());
  EXPECT_EQ(j["final"]["mean"].size(), 58u * 38u);
  EXPECT_EQ(j["final"]["std"].size(), 58u * 38u);
  EXPECT_EQ(j["final"]["knowledge"].size(), 58u * 38u);
  EXPECT_EQ(j["map"]["rows"], 58);
  EXPECT_FALSE(steps[3].contains("mean"));  // per-step maps only with --step-maps
}

TEST(MissionCommand, StepMapsKeepEveryStepsMaps) {
  const std::string path = TempPath("maps.json");
  const CommandRun r = Mission({"--json", path.c_str(), "--step-maps", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::filesystem::remove(path);
  for (const nlohmann::json& step : j["steps"])
    for (const char* key : {"mean", "std", "knowledge"})
      ASSERT_EQ(step[key].size(), 58u * 38u) << key;
  // The last step's maps are the final ones (stored as float32 per step).
  const nlohmann::json& last = j["steps"].back();
  for (size_t i = 0; i < 58u * 38u; i += 97)
    EXPECT_NEAR(last["mean"][i].get<double>(), j["final"]["mean"][i].get<double>(), 1e-6);
}

TEST(MissionCommand, BadInputIsOneLineNamingWhatWasWrong) {
  const std::string bad_config = TempPath("bad.json");
  std::ofstream(bad_config) << R"({"fleet": {"budjet": 5}})";
  const std::string bad_map = TempPath("bad.csv");
  std::ofstream(bad_map) << "0,1\n1\n";
  const std::string good_grid = TempPath("good.csv");
  std::ofstream(good_grid) << "0,0,0,0\n0,1,1,0\n0,1,1,0\n0,0,0,0\n";
  const std::string ypacarai = std::string(LAKEWATCH_SOURCE_DIR) + "/maps/ypacarai.geojson";
  struct Case {
    std::vector<const char*> args;
    std::string needle;
  };
  const Case cases[] = {
      {{"--planner", "genius"}, "planner \"genius\": unknown"},
      {{"--map", "atlantis"}, "map \"atlantis\": no such built-in map"},
      {{"--map-file", bad_map.c_str()}, bad_map + ":2: expected 2 values, found 1"},
      {{"--config", bad_config.c_str()}, bad_config + ": fleet.budjet: unknown key"},
      {{"--sds", "0.1,0.9"}, "fleet.sensor_sds[1]: 0.9 is outside [0.005, 0.5]"},
      {{"--seed", "-1"}, "--seed: -1 is outside"},
      {{"--frobnicate"}, "unknown flag --frobnicate"},
      {{"--map", "ypacarai", "--map-file", "x.csv"}, "either --map or --map-file"},
      {{"--json", "/nonexistent/dir/out.json", "--quiet"},
       "/nonexistent/dir/out.json: cannot write"},
      // A flag the file would override is refused, not ignored.
      {{"--map-file", ypacarai.c_str(), "--cell-size", "62.5"},
       "--cell-size 62.5: " + ypacarai + " fixes its own grid of 250 m cells"},
      {{"--map-file", good_grid.c_str(), "--cell-size", "100"},
       "--cell-size 100: " + good_grid + " is a grid, whose cells are its own"},
  };
  for (const Case& c : cases) {
    const CommandRun r = Mission(c.args);
    EXPECT_EQ(r.code, 2) << c.needle;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  std::filesystem::remove(bad_config);
  std::filesystem::remove(bad_map);
  // The same file's own size given again is no conflict.
  const CommandRun same =
      Mission({"--map-file", ypacarai.c_str(), "--cell-size", "250", "--quiet"});
  EXPECT_EQ(same.code, 0) << same.err;
  std::filesystem::remove(good_grid);
}

TEST(MissionCommand, ReferenceGridRunsWithExplicitDeployment) {
  const std::string grid = std::string(LAKEWATCH_SHARED_DIR) + "/reference/maps/ypacarai_58x38.csv";
  if (!std::filesystem::exists(grid)) GTEST_SKIP() << "no " << grid;
  const std::string config = TempPath("deploy.json");
  std::ofstream(config) << R"({"fleet": {"deployment_cells": [[46,28],[46,31],[49,28],[49,31]]}})";
  const CommandRun r = Mission({"--map-file", grid.c_str(), "--config", config.c_str(), "--quiet"});
  std::filesystem::remove(config);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(58x38, 827 water cells)"), std::string::npos) << r.out;
  // Without deployment cells the 'fixed' deployment cannot work, and says so.
  const CommandRun no_cells = Mission({"--map-file", grid.c_str(), "--quiet"});
  EXPECT_EQ(no_cells.code, 2);
  EXPECT_NE(no_cells.err.find("deployment cells"), std::string::npos) << no_cells.err;
}

TEST(MissionCommand, TheBinaryExitsNonZeroOnBadInput) {
  const std::string cmd = std::string(LAKEWATCH_TEST_BINARY) + " mission --sds nope 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512];
  std::string output;
  while (std::fgets(buf, sizeof buf, p)) output += buf;
  const int status = ::pclose(p);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(output.find("--sds: \"nope\" is not a number"), std::string::npos) << output;
  const std::string help = std::string(LAKEWATCH_TEST_BINARY) + " mission --help > /dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(help.c_str())), 0);
  const std::string unknown = std::string(LAKEWATCH_TEST_BINARY) + " fly 2> /dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(unknown.c_str())), 2);
}

}  // namespace
}  // namespace lakewatch
