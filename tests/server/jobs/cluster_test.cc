// The cluster executor's parts that need no cluster: scontrol's lines read as Slurm writes
// them (captured from Debian's Slurm 22.05), Slurm's states mapped to the API's, the
// settings and a job's request checked in words, the record a restart re-attaches from,
// and a cluster job's tasks run from their folder (`lakewatch jobs task`) as a node runs
// them, merged to the unsharded run. `make test-cluster` runs it all on a real Slurm.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli/jobs_command.h"
#include "evaluation/evaluation_json.h"
#include "evaluation/partial_result.h"
#include "jobs/cluster_record.h"
#include "jobs/cluster_settings.h"
#include "jobs/cluster_task.h"
#include "jobs/job_spec.h"
#include "jobs/slurm.h"
#include "server/server_fixture.h"

namespace lakewatch {
namespace {

using nlohmann::json;

// Three lines of `scontrol show job -o 5` for an array of three tasks, one pending, and
// one of a job cut by its time limit (fields trimmed to those the executor reads and a few
// around them).
constexpr const char* kArray =
    "JobId=5 ArrayJobId=5 ArrayTaskId=2 JobName=lakewatch-j-1 UserId=root(0) Priority=4294901759 "
    "Nice=0 Account=(null) QOS=(null) JobState=RUNNING Reason=None Dependency=(null) Requeue=1 "
    "Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:0 RunTime=00:00:05 TimeLimit=UNLIMITED\n"
    "JobId=7 ArrayJobId=5 ArrayTaskId=1 JobName=lakewatch-j-1 UserId=root(0) JobState=COMPLETED "
    "Reason=None Dependency=(null) ExitCode=0:0 RunTime=00:00:05 TimeLimit=UNLIMITED\n"
    "JobId=5 ArrayJobId=5 ArrayTaskId=0-1 JobName=lakewatch-j-1 UserId=root(0) JobState=PENDING "
    "Reason=Resources Dependency=(null) ExitCode=0:0 TimeLimit=UNLIMITED\n";
constexpr const char* kTimedOut =
    "JobId=10 JobName=lakewatch-j-2 UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=1 "
    "Nice=0 Account=(null) QOS=(null) JobState=TIMEOUT Reason=TimeLimit Dependency=(null) "
    "Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:15 RunTime=00:01:17 "
    "TimeLimit=00:01:00 Command=/tmp/shared/j-2/job.sbatch WorkDir=/tmp/shared/j-2\n";

TEST(Slurm, ScontrolLinesAreReadTaskByTask) {
  Result<std::vector<SlurmTask>> tasks = ParseScontrolJobs(kArray);
  ASSERT_TRUE(tasks.ok()) << tasks.message();
  ASSERT_EQ(tasks.value().size(), 3u);
  EXPECT_EQ(tasks.value()[0].job_id, "5");
  EXPECT_EQ(tasks.value()[0].task, 2);
  EXPECT_EQ(tasks.value()[0].state, "RUNNING");
  EXPECT_EQ(tasks.value()[1].job_id, "7");
  EXPECT_EQ(tasks.value()[1].task, 1);
  EXPECT_EQ(tasks.value()[1].state, "COMPLETED");
  EXPECT_FALSE(tasks.value()[2].task.has_value());
  EXPECT_EQ(tasks.value()[2].pending_tasks, "0-1");
  EXPECT_EQ(tasks.value()[2].reason, "Resources");
  Result<std::vector<SlurmTask>> cut = ParseScontrolJobs(kTimedOut);
  ASSERT_TRUE(cut.ok());
  ASSERT_EQ(cut.value().size(), 1u);
  EXPECT_EQ(cut.value()[0].state, "TIMEOUT");
  EXPECT_EQ(cut.value()[0].reason, "TimeLimit");
  EXPECT_FALSE(cut.value()[0].task.has_value());
  EXPECT_TRUE(cut.value()[0].pending_tasks.empty());
  // "ArrayJobId=" must not be read as "JobId=".
  EXPECT_EQ(
      ParseScontrolJobs("ArrayJobId=4 JobId=9 JobState=FAILED ExitCode=2:0").value()[0].job_id,
      "9");
  EXPECT_EQ(
      ParseScontrolJobs("ArrayJobId=4 JobId=9 JobState=FAILED ExitCode=2:0").value()[0].exit_code,
      2);
  EXPECT_TRUE(ParseScontrolJobs("\n\n").value().empty());
  const Result<std::vector<SlurmTask>> bad = ParseScontrolJobs("No jobs in the system\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("without JobId or JobState"), std::string::npos);
}

TEST(Slurm, StatesMapToTheApisStates) {
  const std::vector<std::pair<const char*, const char*>> table = {
      {"PENDING", "PENDING"},   {"CONFIGURING", "PENDING"},  {"REQUEUED", "PENDING"},
      {"RUNNING", "RUNNING"},   {"COMPLETING", "RUNNING"},   {"COMPLETED", "SUCCEEDED"},
      {"CANCELLED", "STOPPED"}, {"FAILED", "FAILED"},        {"TIMEOUT", "FAILED"},
      {"NODE_FAIL", "FAILED"},  {"OUT_OF_MEMORY", "FAILED"}, {"PREEMPTED", "FAILED"}};
  for (const auto& [slurm, api] : table) EXPECT_STREQ(NameOf(ApiStateOfSlurm(slurm)), api) << slurm;
  EXPECT_TRUE(SlurmStateIsFinal("TIMEOUT"));
  EXPECT_FALSE(SlurmStateIsFinal("RUNNING"));
  EXPECT_FALSE(SlurmStateIsFinal("PENDING"));
}

TEST(Slurm, ACommandsOutputAndStatusAreKeptAndAMissingOneIsSaidInWords) {
  Result<CommandOutput> run = RunCommand({"sh", "-c", "echo out; echo err >&2; exit 3"});
  ASSERT_TRUE(run.ok()) << run.message();
  EXPECT_EQ(run.value().out, "out\n");
  EXPECT_EQ(run.value().err, "err\n");
  EXPECT_EQ(run.value().exit_code, 3);
  Result<CommandOutput> missing = RunCommand({"lakewatch-no-such-command"});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(missing.message().find("lakewatch-no-such-command: not found"), std::string::npos);
}

TEST(ClusterSettings, TimeLimitsAreSlurmsForms) {
  for (const char* ok : {"1", "90", "10:00", "04:00:00", "2-12", "2-12:30", "1-00:00:00"})
    EXPECT_TRUE(CheckSlurmTimeLimit(ok, "t").ok()) << ok;
  for (const char* bad :
       {"", "1h", "-1", "1:", ":30", "1::2", "1:2:3:4", "1-2-3", "1:2-3", "12; rm -rf /"}) {
    const Status st = CheckSlurmTimeLimit(bad, "cluster.time_limit");
    EXPECT_FALSE(st.ok()) << bad;
    EXPECT_EQ(st.message().rfind("cluster.time_limit: ", 0), 0u) << st.message();
  }
  ClusterSettings s;
  ASSERT_TRUE(ApplyClusterJson(R"({"executor": "slurm", "cluster_dir": "/shared",
      "partition": "cpu", "time_limit": "04:00:00", "cpus_per_task": 2, "max_resubmits": 5})",
                               s)
                  .ok());
  EXPECT_EQ(s.executor, "slurm");
  EXPECT_EQ(s.dir, "/shared");
  EXPECT_EQ(s.cpus_per_task, 2);
  EXPECT_EQ(s.max_resubmits, 5);
  EXPECT_EQ(ApplyClusterJson(R"({"executor": "k8s"})", s).message(),
            "executor: expected \"local\" or \"slurm\"");
  EXPECT_NE(ApplyClusterJson(R"({"queue": "x"})", s).message().find("queue"), std::string::npos);
}

TEST(ClusterSettings, AJobsRequestIsCheckedAgainstTheServersCluster) {
  ClusterSettings none;
  auto read = [](const json& body, const std::string& type, const ClusterSettings& s) {
    return ReadClusterRequest(body.dump(), JobTypeNamed(type).value(), s);
  };
  auto message = [&](const json& body, const std::string& type, const ClusterSettings& s) {
    Result<ClusterRequest> r = read(body, type, s);
    return r.ok() ? std::string("ok") : r.message();
  };
  EXPECT_EQ(message(json::object(), "train", none), "ok");
  EXPECT_NE(message({{"executor", "slurm"}}, "train", none).find("this server has no cluster"),
            std::string::npos);
  ClusterSettings slurm;
  slurm.dir = "/shared";
  slurm.executor = "slurm";
  EXPECT_EQ(read(json::object(), "train", slurm).value().executor, "slurm");
  EXPECT_EQ(read({{"executor", "local"}}, "train", slurm).value().executor, "local");
  EXPECT_NE(message(json::object(), "sweep", slurm).find("a sweep runs on the server's own cores"),
            std::string::npos);
  EXPECT_EQ(message({{"cluster", {{"actors", 2}}}}, "evaluate", slurm),
            "cluster.actors: only a train job has actors");
  EXPECT_EQ(message({{"executor", "local"}, {"cluster", {{"actors", 2}}}}, "train", slurm),
            "cluster: only a job run on Slurm (\"executor\": \"slurm\") takes it");
  EXPECT_EQ(message({{"cluster", {{"partition", "a b"}}}}, "train", slurm),
            "cluster: a partition or account is letters, digits, _ - . only");
  EXPECT_NE(message({{"cluster", {{"nodes", 2}}}}, "train", slurm).find("cluster.nodes"),
            std::string::npos);
  const ClusterRequest r =
      read({{"cluster", {{"actors", 2}, {"time_limit", "1"}}}}, "train", slurm).value();
  EXPECT_EQ(r.actors, 2);
  EXPECT_EQ(r.time_limit, "1");
}

TEST(ClusterRecord, RoundTripsThroughItsColumn) {
  ClusterRecord r;
  r.request.executor = "slurm";
  r.request.actors = 2;
  r.request.time_limit = "1";
  r.dir = "/shared/j-1";
  r.slurm_job_id = "42";
  r.attempt = 2;
  r.slurm_state = "RUNNING";
  r.slurm_reason = "None";
  r.shards = 3;
  r.read_bytes = {{"train/log.csv", 1234}, {"logs/attempt-1.out", 56}};
  r.next_episode = 77;
  r.next_evaluation = 51;
  Result<ClusterRecord> back = ClusterRecordFromJson(ClusterRecordToJson(r));
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(ClusterRecordToJson(back.value()), ClusterRecordToJson(r));
  EXPECT_EQ(back.value().read_bytes.at("train/log.csv"), 1234);
  EXPECT_EQ(ClusterRecordFromJson(R"({"executor": "slurm"})").status().code(),
            StatusCode::kInternal);
}

// Without scheduler: the three tasks of an evaluate job run from its folder as three nodes
// would run them, and their parts merge to exactly the unsharded run.
TEST(ClusterTask, AnEvaluateJobsTasksRunFromItsFolderAndMergeToTheUnshardedRun) {
  const std::string dir = testing::FreshDir("cluster_task");
  std::filesystem::create_directories(dir);
  const json spec = json::parse(R"({"seed": 9, "shards": 3, "evaluation": {"sds_sets":
      [[0.02, 0.2]], "planners": ["random", "lawnmower"], "episodes": 4}, "fleet": {"budget": 30}})");
  ClusterTask task;
  task.job_id = "j-0123456789abcdef";
  task.type = JobType::kEvaluate;
  task.spec_json = spec.dump();
  task.shards = 3;
  ASSERT_TRUE(WriteClusterTask(dir, task).ok());
  Result<ClusterTask> read = ReadClusterTask(dir);
  ASSERT_TRUE(read.ok()) << read.message();
  EXPECT_EQ(read.value().shards, 3);
  std::vector<NamedShard> parts;
  for (int k = 0; k < 3; ++k) {
    Status st = RunClusterTask(dir, k);
    ASSERT_TRUE(st.ok()) << st.message();
    std::ifstream exit(ExitPath(dir, k));
    std::string line;
    std::getline(exit, line);
    EXPECT_EQ(line, "0");
    json part;
    std::ifstream(PartPath(dir, k)) >> part;
    parts.push_back({"part " + std::to_string(k), PartialFromJson(part, "part").take()});
  }
  EvaluateJobSpec whole =
      std::get<EvaluateJobSpec>(ReadJobSpec(JobType::kEvaluate, spec.dump(), JobLimits{}).take());
  whole.spec.threads = 1;
  json expected = ToJson(RunEvaluation(whole.spec).take());
  json merged = ToJson(MergeShards(parts).take());
  for (json* j : {&expected, &merged}) {
    j->erase("wall_seconds");
    j->erase("threads");
    for (json& group : (*j)["results"]) group.erase("step_ms_median");
  }
  EXPECT_EQ(merged, expected);
  // A task outside the array is refused in words, and its exit file says why.
  const Status outside = RunClusterTask(dir, 3);
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.message().find("the job has shards 0..2"), std::string::npos);
  std::ifstream exit(ExitPath(dir, 3));
  std::string line;
  std::getline(exit, line);
  EXPECT_EQ(line.rfind("1 task 3: the job has shards 0..2", 0), 0u) << line;
  std::filesystem::remove_all(dir);
}

TEST(ClusterTask, ABrokenTaskFileIsRefusedInWords) {
  const std::string dir = testing::FreshDir("cluster_task_bad");
  std::filesystem::create_directories(dir);
  auto refused = [&](const std::string& text) {
    std::ofstream(dir + "/task.json") << text;
    Result<ClusterTask> t = ReadClusterTask(dir);
    return t.ok() ? std::string("ok") : t.message();
  };
  EXPECT_NE(refused("{").find("task.json"), std::string::npos);
  EXPECT_NE(refused(R"({"type": "train", "spec": {}})").find("not a Lakewatch cluster task"),
            std::string::npos);
  EXPECT_NE(refused(R"({"lakewatch_cluster_task": 1, "type": "sweep", "spec": {}})")
                .find("type: expected \"train\" or \"evaluate\""),
            std::string::npos);
  EXPECT_NE(refused(R"({"lakewatch_cluster_task": 1, "type": "evaluate", "spec": {},
                        "policy": "../../etc/passwd"})")
                .find("a path inside the job's folder"),
            std::string::npos);
  EXPECT_NE(refused(R"({"lakewatch_cluster_task": 1, "type": "evaluate", "spec": {},
                        "shards": 0})")
                .find("shards in [1, 4096]"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(ClusterJobs, ASlurmJobOnAServerWithoutAClusterIsRefusedInWords) {
  testing::TestServer s("cluster_none");
  ASSERT_TRUE(s.server);
  const json spec = {{"evaluation", {{"planners", {"random"}}, {"episodes", 1}}}};
  const testing::TestServer::Reply refused =
      s.Post("/api/v1/jobs", {{"type", "evaluate"}, {"spec", spec}, {"executor", "slurm"}});
  testing::ExpectError(refused, 400, "invalid_parameter");
  EXPECT_NE(refused.body.dump().find("this server has no cluster"), std::string::npos)
      << refused.body.dump();
  const testing::TestServer::Reply local =
      s.Post("/api/v1/jobs", {{"type", "evaluate"}, {"spec", spec}});
  ASSERT_EQ(local.status, 201) << local.raw;
  EXPECT_EQ(local.body["executor"], "local");
  EXPECT_FALSE(local.body.contains("cluster"));
}

// `lakewatch jobs manifest ID`: the job as a ConfigMap and an Indexed Job whose pods run
// `lakewatch jobs task`; the ConfigMap's task.json, run as pod 1 would run it, makes shard
// 1's part.
TEST(ClusterJobs, AnEvaluateJobPrintsAsAKubernetesIndexedJobWhoseTaskRuns) {
  const std::string data = testing::FreshDir("cluster_manifest");
  std::string id, train;
  {
    ServerOptions options;
    options.data_dir = data;
    testing::TestServer s("cluster_manifest", options);
    ASSERT_TRUE(s.server);
    const json spec = {{"seed", 4},
                       {"shards", 2},
                       {"evaluation", {{"planners", {"random", "ddqn"}}, {"episodes", 2}}},
                       {"fleet", {{"budget", 20}}}};
    id = s.Post("/api/v1/jobs", {{"type", "evaluate"}, {"spec", spec}}).body["id"];
    train = s.Post("/api/v1/jobs",
                   {{"type", "train"}, {"spec", {{"episodes", 1}, {"learning_starts", 0}}}})
                .body["id"];
    for (const std::string& job : {id, train})
      s.WaitFor("/api/v1/jobs/" + job, [](const json& j) {
        return j.value("state", "") == "SUCCEEDED" || j.value("state", "") == "FAILED";
      });
    s.server.reset();
    s.options.data_dir = testing::FreshDir("cluster_manifest_unused");  // keep `data`
  }
  auto manifest = [&](std::vector<std::string> args, std::string* text) {
    std::vector<const char*> argv = {"lakewatch", "jobs", "manifest"};
    for (const std::string& a : args) argv.push_back(a.c_str());
    std::ostringstream out, err;
    const int code = JobsCommand(static_cast<int>(argv.size()), argv.data(), out, err);
    *text = code == 0 ? out.str() : err.str();
    return code;
  };
  std::string yaml;
  ASSERT_EQ(manifest({id, "--data-dir", data, "--image", "registry.local/lakewatch:1"}, &yaml), 0)
      << yaml;
  for (const char* expected :
       {"kind: ConfigMap", "kind: Job", "completionMode: Indexed", "completions: 2",
        "parallelism: 2", "backoffLimitPerIndex: 2", "image: \"registry.local/lakewatch:1\"",
        "claimName: \"lakewatch-results\"", "lakewatch jobs task \\\"$dir\\\"",
        "cp /opt/lakewatch/policies/ddqn-any-lake/policy.pt"})
    EXPECT_NE(yaml.find(expected), std::string::npos) << expected << "\n" << yaml;
  // The ConfigMap's task.json: a JSON string on one line (YAML reads it as the same text).
  const std::string key = "  task.json: ";
  const size_t at = yaml.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::string scalar = yaml.substr(at + key.size(), yaml.find('\n', at) - at - key.size());
  const std::string task_dir = testing::FreshDir("cluster_manifest_task");
  std::filesystem::create_directories(task_dir + "/policy");
  std::ofstream(task_dir + "/task.json") << json::parse(scalar).get<std::string>();
  // What the pod's command copies from the image.
  const std::string bundled = std::string(LAKEWATCH_SOURCE_DIR) + "/policies/ddqn-any-lake";
  std::filesystem::copy_file(bundled + "/policy.pt", task_dir + "/policy/policy.pt");
  std::filesystem::copy_file(bundled + "/config.json", task_dir + "/policy/config.json");
  Status ran = RunClusterTask(task_dir, 1);
  ASSERT_TRUE(ran.ok()) << ran.message();
  EXPECT_TRUE(std::filesystem::exists(PartPath(task_dir, 1)));
  std::string message;
  EXPECT_EQ(manifest({train, "--data-dir", data}, &message), 2);
  EXPECT_NE(message.find("is a train job: a manifest is made for evaluate jobs"), std::string::npos)
      << message;
  EXPECT_EQ(manifest({"j-0000000000000000", "--data-dir", data}, &message), 2);
  EXPECT_NE(message.find("no job \"j-0000000000000000\""), std::string::npos) << message;
  EXPECT_EQ(manifest({id, "--data-dir", data + "/nowhere"}, &message), 2);
  EXPECT_NE(message.find("no server database there"), std::string::npos) << message;
  std::filesystem::remove_all(data);
  std::filesystem::remove_all(task_dir);
}

}  // namespace
}  // namespace lakewatch
