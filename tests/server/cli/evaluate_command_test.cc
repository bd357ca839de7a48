#include "cli/evaluate_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "server/cli/command_run.h"

namespace lakewatch {
namespace {

using testing::CommandRun;

CommandRun Evaluate(std::vector<const char*> args) {
  return testing::Call(EvaluateCommand, "evaluate", std::move(args));
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("lakewatch_eval_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(EvaluateCommand, TwoFleetsTwoPlannersTableJsonAndCsv) {
  const std::string json = TempPath("r.json"), csv = TempPath("r.csv");
  const CommandRun r = Evaluate({"--sds", "0.007,0.020,0.056,0.091", "--sds", "0.2,0.3",
                                 "--planners", "random,lawnmower", "--episodes", "2", "--json",
                                 json.c_str(), "--csv", csv.c_str(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet: no progress bar
  EXPECT_NE(r.out.find("| Agents | Planner | RMSE 33%"), std::string::npos);
  EXPECT_NE(r.out.find("| [0.200, 0.300] | lawnmower |"), std::string::npos) << r.out;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["results"].size(), 4u);
  EXPECT_EQ(j["results"][3]["planner"], "lawnmower");
  std::ifstream c(csv);
  std::string header;
  std::getline(c, header);
  EXPECT_EQ(header,
            "planner,sds,episode,step,active,rmse,wrmse_peaks,mse,wmse_peaks,r2,mean_reward");
  std::filesystem::remove(json);
  std::filesystem::remove(csv);
}

// Several trained networks in one table, each a planner of its own; a sweep's folder
// stands for every point's policy, A+B for an ensemble of A and B.
TEST(EvaluateCommand, PoliciesAreComparedInOneTable) {
  const std::string policies = std::string(LAKEWATCH_SOURCE_DIR) + "/policies";
  const std::string sweep = TempPath("sweep");
  std::filesystem::create_directories(sweep + "/point-0");
  std::filesystem::create_directories(sweep + "/point-1");
  // Each copy with its config.json, which says through which views of the grid it plans.
  for (const char* k : {"0", "1"})
    for (const char* file : {"policy.pt", "config.json"})
      std::filesystem::copy_file(policies + "/ddqn-any-lake/" + file,
                                 sweep + "/point-" + k + "/" + file);
  const std::string list = policies + "/ddqn-any-lake/policy.pt," + policies +
                           "/ddqn-ypacarai/policy.pt," + sweep + "," + sweep +
                           "/point-0/policy.pt+" + sweep + "/point-1/policy.pt";
  const std::string json = TempPath("policies.json");
  const CommandRun r = Evaluate({"--planners", "random,ddqn", "--policies", list.c_str(),
                                 "--episodes", "2", "--json", json.c_str(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<std::string> planners;
  for (const nlohmann::json& g : j["results"]) planners.push_back(g["planner"]);
  EXPECT_EQ(planners,
            (std::vector<std::string>{"random", "ddqn:ddqn-any-lake", "ddqn:ddqn-ypacarai",
                                      "ddqn:point-0", "ddqn:point-1", "ddqn:point-0+point-1"}));
  // The same network twice measures the same, alone or as an ensemble of two copies.
  EXPECT_EQ(j["results"][1]["metrics"]["rmse_100"]["mean"],
            j["results"][3]["metrics"]["rmse_100"]["mean"]);
  EXPECT_EQ(j["results"][1]["metrics"]["rmse_100"]["mean"],
            j["results"][5]["metrics"]["rmse_100"]["mean"]);
  const CommandRun missing = Evaluate({"--policies", "/no/such.pt", "--episodes", "1"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("--policies: /no/such.pt: no such file"), std::string::npos);
  const std::string half = policies + "/ddqn-any-lake/policy.pt+/no/such.pt";
  const CommandRun half_missing = Evaluate({"--policies", half.c_str(), "--episodes", "1"});
  EXPECT_EQ(half_missing.code, 2);
  EXPECT_NE(half_missing.err.find("--policies: /no/such.pt: no such file"), std::string::npos)
      << half_missing.err;
  std::filesystem::remove_all(sweep);
  std::filesystem::remove(json);
}

TEST(EvaluateCommand, ProgressGoesToStderr) {
  const CommandRun r = Evaluate({"--planners", "random", "--episodes", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("evaluate ["), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2/2 episodes"), std::string::npos) << r.err;
}

TEST(EvaluateCommand, BadInputNamesWhatWasWrong) {
  const std::string suite = TempPath("suite.json");
  std::ofstream(suite) << R"({"evaluation": {"planners": ["random"], "episode": 3}})";
  const std::string fixed = std::string(LAKEWATCH_SOURCE_DIR) + "/policies/ddqn-ypacarai/policy.pt";
  struct Case {
    std::vector<const char*> args;
    std::string needle;
  };
  const Case cases[] = {
      {{"--planners", "random,psychic"}, "planner \"psychic\": unknown"},
      {{"--episodes", "0"}, "--episodes: 0 is outside"},
      {{"--sds", "0.1,x"}, "--sds: \"x\" is not a number"},
      {{"--threads", "-2"}, "--threads: -2 is outside"},
      {{"--config", suite.c_str()}, "evaluation.episode: unknown key"},
      {{"--planners", "ddqn", "--symmetries", "3"}, "--symmetries: expected 1, 4 or 8, got 3"},
      {{"--policies", fixed.c_str(), "--symmetries", "8"},
       "ddqn-ypacarai/policy.pt takes a map of fixed size, which 8 symmetries would transpose"},
  };
  for (const Case& c : cases) {
    const CommandRun r = Evaluate(c.args);
    EXPECT_EQ(r.code, 2) << c.needle;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
  }
  std::filesystem::remove(suite);
}

TEST(EvaluateCommand, ShardFromFlagSlurmAndIndexedJobs) {
  EXPECT_EQ(ParseShard("2/5").value(), std::make_pair(2, 5));
  EXPECT_FALSE(ParseShard("5/5").ok());
  EXPECT_FALSE(ParseShard("a/5").ok());
  EXPECT_FALSE(ParseShard("3").ok());
  ::setenv("SLURM_ARRAY_TASK_ID", "3", 1);  // a job array --array=1-4: ids 1..4
  ::setenv("SLURM_ARRAY_TASK_MIN", "1", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  EXPECT_EQ(ParseShard("slurm").value(), std::make_pair(2, 4));
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  EXPECT_NE(ParseShard("slurm").message().find("SLURM_ARRAY_TASK_COUNT"), std::string::npos);
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_MIN");
  ::setenv("JOB_COMPLETION_INDEX", "6", 1);
  EXPECT_EQ(ParseShard("indexed/7").value(), std::make_pair(6, 7));
  EXPECT_FALSE(ParseShard("indexed/6").ok());
  ::unsetenv("JOB_COMPLETION_INDEX");
  EXPECT_NE(ParseShard("indexed/7").message().find("JOB_COMPLETION_INDEX"), std::string::npos);
}

}  // namespace
}  // namespace lakewatch
