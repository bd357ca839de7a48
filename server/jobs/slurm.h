// The Slurm commands the cluster executor drives, run as processes (never through a shell):
// sbatch to submit, scontrol to read a job's state (every task of an array, with Slurm's
// reason and exit code), scancel to stop it. No accounting database is needed: scontrol
// knows a finished job for MinJobAge seconds (300 by default), and each task also leaves
// an exit file in the job's shared folder that outlives it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "api/job_types.h"
#include "core/status.h"

namespace lakewatch {

// A command's exit status and what it wrote to stdout and stderr.
struct CommandOutput {
  int exit_code = 0;
  std::string out, err;
};
// Runs argv[0] (looked up in PATH) with the arguments, waits for it.
Result<CommandOutput> RunCommand(const std::vector<std::string>& argv);

// One Slurm job or one task of an array, as scontrol reports it.
struct SlurmTask {
  std::string job_id;       // the task's own JobId
  std::optional<int> task;  // ArrayTaskId; none for a job without an array
  std::string state;        // JobState: PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, ...
  std::string reason;       // Reason: None, Resources, NonZeroExitCode, TimeLimit, ...
  int exit_code = 0;        // ExitCode's first half
  // An array whose tasks have not all been split off yet is one line with a range
  // ("ArrayTaskId=0-2"); its tasks are pending.
  std::string pending_tasks;  // that range, or ""
};

// `scontrol show job -o ID`'s lines (one per job or array task).
Result<std::vector<SlurmTask>> ParseScontrolJobs(const std::string& text);

// The job API's state for a Slurm state: PENDING (Slurm's PENDING, CONFIGURING, REQUEUED,
// SUSPENDED...), RUNNING (RUNNING, COMPLETING), SUCCEEDED (COMPLETED), STOPPED (CANCELLED),
// or FAILED (FAILED, TIMEOUT, NODE_FAIL, OUT_OF_MEMORY, BOOT_FAIL, DEADLINE, PREEMPTED).
JobState ApiStateOfSlurm(const std::string& slurm_state);
bool SlurmStateIsFinal(const std::string& slurm_state);

// What the cluster executor submits with (serve --executor slurm, or a job's "cluster").
struct SlurmSubmission {
  std::string script;  // the batch script
  std::string chdir;   // --chdir
  std::string output;  // --output pattern (%a: the array task)
  std::string job_name;
  std::string array;  // --array, e.g. "0-2" or "1,2"; "" for none
  int tasks = 1;      // --ntasks
  int cpus_per_task = 1;
  std::string partition, account, time_limit;  // "" leaves Slurm's defaults
  std::vector<std::string> script_args;
};

// sbatch --parsable: the job id, or sbatch's own words on failure.
Result<std::string> SubmitToSlurm(const SlurmSubmission& s);
// The job's tasks; an empty list when Slurm no longer knows the job.
Result<std::vector<SlurmTask>> QuerySlurm(const std::string& job_id);
Status CancelSlurmJob(const std::string& job_id);

}  // namespace lakewatch
