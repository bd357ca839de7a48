#include "cli/jobs_command.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/flags.h"
#include "common/identifier.h"
#include "jobs/cluster_task.h"
#include "jobs/job_spec.h"
#include "rl/policy_library.h"
#include "store/database.h"

namespace lakewatch {

using nlohmann::json;

namespace {

constexpr const char* kUsage =
    "usage: lakewatch jobs <task|manifest> ...\n"
    "  task DIR [--task K]   run one task of the cluster job in DIR (what each Slurm task\n"
    "                        or Kubernetes pod runs)\n"
    "  manifest ID           print an evaluate job as a Kubernetes Indexed Job (YAML)\n"
    "\n"
    "Run 'lakewatch jobs task --help' or 'lakewatch jobs manifest --help' for their flags.\n";

int Task(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("jobs task",
                "Runs one task of a cluster job from its shared folder DIR (written by\n"
                "`lakewatch serve --executor slurm`, or by the manifest's ConfigMap): an\n"
                "evaluate job's shard K (default: SLURM_ARRAY_TASK_ID, else\n"
                "JOB_COMPLETION_INDEX) into DIR/part-K.json, or a train job (the learner or\n"
                "an actor by SLURM_PROCID) into DIR/train/, resuming from its checkpoint\n"
                "when there is one. SIGTERM checkpoints and ends a training run.");
  flags.Add("task", "K", "this task's index (overrides the environment's)");
  flags.AllowPositional("DIR [--task K]");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  if (flags.Positional().size() != 1) {
    err << "lakewatch: jobs task: give the job's folder (lakewatch jobs task DIR)\n";
    return 2;
  }
  const std::string dir = flags.Positional()[0];
  std::optional<int> task;
  if (flags.Has("task")) {
    Result<int64_t> k = flags.GetInt("task", 0, 4095);
    if (!k.ok()) {
      err << "lakewatch: " << k.message() << "\n";
      return 2;
    }
    task = static_cast<int>(k.value());
  }
  Status st = RunClusterTask(dir, task);
  if (!st.ok()) {
    err << "lakewatch: jobs task " << dir << ": " << st.message() << "\n";
    return 1;
  }
  out << "jobs task " << dir << ": done\n";
  return 0;
}

// A string as a YAML double-quoted scalar (JSON's escaping is YAML's).
std::string Quoted(const std::string& s) { return json(s).dump(); }

int Manifest(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("jobs manifest",
                "Prints an evaluate job of the server's database as a Kubernetes Indexed Job:\n"
                "a ConfigMap holding its task.json and a Job of N pods (N = the job's\n"
                "shards), pod k running `lakewatch jobs task` for shard k in the image and\n"
                "writing part-k.json to the volume claim under /results/ID/. Apply it with\n"
                "`kubectl apply -f`, wait for the Job to complete, then merge:\n"
                "`lakewatch merge /results/ID/part-*.json`.");
  flags.Add("data-dir", "DIR", "the server's data folder (its lakewatch.db)", "lakewatch-data");
  flags.Add("image", "IMAGE", "the image built from the Dockerfile", "lakewatch:latest");
  flags.Add("claim", "NAME", "the PersistentVolumeClaim mounted at /results", "lakewatch-results");
  flags.Add("retries", "N", "retries of each failed index (backoffLimitPerIndex)", "2");
  flags.AllowPositional("ID [flags]");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  if (flags.Positional().size() != 1) {
    err << "lakewatch: jobs manifest: give the job's id (lakewatch jobs manifest ID)\n";
    return 2;
  }
  const std::string id = flags.Positional()[0];
  auto fail = [&](const std::string& message) {
    err << "lakewatch: jobs manifest: " << message << "\n";
    return 2;
  };
  Result<int64_t> retries = flags.GetInt("retries", 0, 100);
  if (!retries.ok()) return fail(retries.message());
  const std::string db_path = flags.Get("data-dir") + "/lakewatch.db";
  if (!std::filesystem::exists(db_path))
    return fail(db_path + ": no server database there (give --data-dir)");
  if (!IsValidId(id, 'j')) return fail("\"" + id + "\" is not a job id (j...)");
  Result<std::unique_ptr<Database>> db = Database::Open(db_path);
  if (!db.ok()) return fail(db.message());
  Result<std::vector<SqlRow>> rows =
      db.value()->Query("SELECT type, spec FROM jobs WHERE id = ?1", {id});
  if (!rows.ok()) return fail(rows.message());
  if (rows.value().empty()) return fail("no job \"" + id + "\" in " + db_path);
  if (rows.value()[0].Text(0) != "evaluate")
    return fail("job " + id + " is a " + rows.value()[0].Text(0) +
                " job: a manifest is made for evaluate jobs");
  const std::string spec_json = rows.value()[0].Text(1);
  Result<JobSpec> read = ReadJobSpec(JobType::kEvaluate, spec_json, JobLimits{});
  if (!read.ok()) return fail(read.message());
  const EvaluateJobSpec& spec = std::get<EvaluateJobSpec>(read.value());
  ClusterTask task;
  task.job_id = id;
  task.type = JobType::kEvaluate;
  task.spec_json = spec_json;
  task.shards = spec.shards;
  std::string copy_policy;
  const auto& planners = spec.spec.planners;
  if (std::find(planners.begin(), planners.end(), "ddqn") != planners.end()) {
    const std::string name = spec.policy.empty() ? kBundledPolicy : spec.policy;
    bool bundled = false;
    for (const PolicyInfo& p : ListPolicies()) bundled |= p.name == name;
    if (!bundled)
      return fail("policy \"" + name +
                  "\" is not one of the image's bundled policies (a job's policy lives on the "
                  "server only: copy it into the image's policies/ to use it here)");
    task.policy = "policy/policy.pt";
    copy_policy = "mkdir -p \"$dir/policy\" && cp /opt/lakewatch/policies/" + name +
                  "/policy.pt /opt/lakewatch/policies/" + name +
                  "/config.json \"$dir/policy/\" && ";
  }
  const std::string name = "lakewatch-eval-" + id;
  const std::string shards = std::to_string(task.shards);
  out << "# Lakewatch evaluate job " << id << " as a Kubernetes Indexed Job (" << shards
      << " pods), made by `lakewatch jobs manifest`.\n"
      << "#   kubectl apply -f THIS.yaml\n"
      << "#   kubectl wait --for=condition=complete job/" << name << " --timeout=24h\n"
      << "#   lakewatch merge /results/" << id << "/part-*.json   (in a pod on the volume)\n"
      << "apiVersion: v1\nkind: ConfigMap\nmetadata:\n  name: " << name << "\ndata:\n"
      << "  task.json: " << Quoted(ClusterTaskToJson(task)) << "\n"
      << "---\napiVersion: batch/v1\nkind: Job\nmetadata:\n  name: " << name << "\nspec:\n"
      << "  completionMode: Indexed\n  completions: " << shards << "\n  parallelism: " << shards
      << "\n  backoffLimitPerIndex: " << retries.value() << "\n  maxFailedIndexes: 0\n"
      << "  template:\n    spec:\n      restartPolicy: Never\n      containers:\n"
      << "        - name: evaluate\n          image: " << Quoted(flags.Get("image")) << "\n"
      << "          command: [\"sh\", \"-c\"]\n          args:\n            - "
      << Quoted("dir=/results/" + id + " && mkdir -p \"$dir\" && cp /task/task.json \"$dir/\" && " +
                copy_policy + "exec /opt/lakewatch/build/lakewatch jobs task \"$dir\"")
      << "\n          resources:\n            requests: {cpu: \"1\", memory: \"1Gi\"}\n"
      << "            limits: {cpu: \"1\", memory: \"2Gi\"}\n"
      << "          volumeMounts:\n            - {name: results, mountPath: /results}\n"
      << "            - {name: task, mountPath: /task}\n"
      << "      volumes:\n        - name: results\n          persistentVolumeClaim:\n"
      << "            claimName: " << Quoted(flags.Get("claim")) << "\n"
      << "        - name: task\n          configMap:\n            name: " << name << "\n";
  return 0;
}

}  // namespace

int JobsCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  if (argc < 3 || !std::strcmp(argv[2], "--help") || !std::strcmp(argv[2], "-h") ||
      !std::strcmp(argv[2], "help")) {
    out << kUsage;
    return argc < 3 ? 2 : 0;
  }
  const std::string what = argv[2];
  if (what == "task") return Task(argc - 1, argv + 1, out, err);
  if (what == "manifest") return Manifest(argc - 1, argv + 1, out, err);
  err << "lakewatch: jobs: unknown subcommand \"" << what << "\"\n" << kUsage;
  return 2;
}

}  // namespace lakewatch
