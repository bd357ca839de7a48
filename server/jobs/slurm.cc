#include "jobs/slurm.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

extern char** environ;

namespace lakewatch {

Result<CommandOutput> RunCommand(const std::vector<std::string>& argv) {
  if (argv.empty()) return Status::Internal("RunCommand: no command");
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0)
    return Status::IoError("pipe: " + std::string(strerror(errno)));
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return Status::IoError("pipe: " + std::string(strerror(errno)));
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // posix_spawn, not fork: fork runs the atfork handlers (OpenBLAS's deadlocks when two
  // threads fork at once), and the server has many threads.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);  // the server blocks signals on its threads
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, args[0], &actions, &attributes, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (spawned != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    if (spawned == ENOENT)
      return Status::Unavailable(argv[0] + ": not found (is Slurm's client installed here?)");
    return Status::IoError(argv[0] + ": cannot start: " + std::string(strerror(spawned)));
  }
  CommandOutput result;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* into[2] = {&result.out, &result.err};
  int open = 2;
  char buffer[4096];
  while (open > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        into[i]->append(buffer, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open;
      }
    }
  }
  for (pollfd& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

namespace {

// The value of `key=` in one scontrol line ("" if absent). Values hold no spaces for the
// keys read here.
std::string Field(const std::string& line, const std::string& key) {
  const std::string wanted = key + "=";
  size_t at = 0;
  while ((at = line.find(wanted, at)) != std::string::npos) {
    if (at == 0 || line[at - 1] == ' ') {
      const size_t from = at + wanted.size();
      const size_t end = line.find(' ', from);
      return line.substr(from, end == std::string::npos ? std::string::npos : end - from);
    }
    at += wanted.size();
  }
  return "";
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

Result<std::vector<SlurmTask>> ParseScontrolJobs(const std::string& text) {
  std::vector<SlurmTask> tasks;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    line = Trim(line);
    if (line.empty()) continue;
    SlurmTask t;
    t.job_id = Field(line, "JobId");
    t.state = Field(line, "JobState");
    if (t.job_id.empty() || t.state.empty())
      return Status::InvalidArgument("scontrol: a line without JobId or JobState: \"" +
                                     line.substr(0, 80) + "\"");
    t.reason = Field(line, "Reason");
    const std::string exit = Field(line, "ExitCode");
    if (!exit.empty()) t.exit_code = std::atoi(exit.c_str());
    const std::string task = Field(line, "ArrayTaskId");
    if (!task.empty() && task != "N/A") {
      if (task.find_first_not_of("0123456789") == std::string::npos) {
        t.task = std::atoi(task.c_str());
      } else {
        t.pending_tasks = task;  // "0-2", "1,3-4", "0-9%2": not split off yet
      }
    }
    tasks.push_back(std::move(t));
  }
  return tasks;
}

JobState ApiStateOfSlurm(const std::string& s) {
  if (s == "RUNNING" || s == "COMPLETING" || s == "STAGE_OUT") return JobState::kRunning;
  if (s == "COMPLETED") return JobState::kSucceeded;
  if (s == "CANCELLED") return JobState::kStopped;
  if (SlurmStateIsFinal(s)) return JobState::kFailed;
  return JobState::kPending;  // PENDING, CONFIGURING, REQUEUED, RESIZING, SUSPENDED, ...
}

bool SlurmStateIsFinal(const std::string& s) {
  for (const char* final : {"COMPLETED", "CANCELLED", "FAILED", "TIMEOUT", "NODE_FAIL",
                            "OUT_OF_MEMORY", "BOOT_FAIL", "DEADLINE", "PREEMPTED", "SPECIAL_EXIT"})
    if (s == final) return true;
  return false;
}

Result<std::string> SubmitToSlurm(const SlurmSubmission& s) {
  std::vector<std::string> argv = {"sbatch",
                                   "--parsable",
                                   "--job-name=" + s.job_name,
                                   "--chdir=" + s.chdir,
                                   "--output=" + s.output,
                                   "--ntasks=" + std::to_string(s.tasks),
                                   "--cpus-per-task=" + std::to_string(s.cpus_per_task)};
  if (!s.array.empty()) argv.push_back("--array=" + s.array);
  if (!s.partition.empty()) argv.push_back("--partition=" + s.partition);
  if (!s.account.empty()) argv.push_back("--account=" + s.account);
  if (!s.time_limit.empty()) argv.push_back("--time=" + s.time_limit);
  argv.push_back(s.script);
  argv.insert(argv.end(), s.script_args.begin(), s.script_args.end());
  CommandOutput run;
  LW_ASSIGN_OR_RETURN(run, RunCommand(argv));
  if (run.exit_code != 0)
    return Status::Unavailable("sbatch refused the job: " +
                               Trim(run.err.empty() ? run.out : run.err));
  // --parsable: "ID" or "ID;CLUSTER".
  std::string id = Trim(run.out);
  id = id.substr(0, id.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    return Status::Unavailable("sbatch answered no job id: \"" + Trim(run.out) + "\"");
  return id;
}

Result<std::vector<SlurmTask>> QuerySlurm(const std::string& job_id) {
  CommandOutput run;
  LW_ASSIGN_OR_RETURN(run, RunCommand({"scontrol", "show", "job", "-o", job_id}));
  if (run.exit_code != 0) {
    if (run.err.find("Invalid job id") != std::string::npos) return std::vector<SlurmTask>();
    return Status::Unavailable("scontrol: " + Trim(run.err));
  }
  return ParseScontrolJobs(run.out);
}

Status CancelSlurmJob(const std::string& job_id) {
  CommandOutput run;
  LW_ASSIGN_OR_RETURN(run, RunCommand({"scancel", job_id}));
  if (run.exit_code != 0) return Status::Unavailable("scancel " + job_id + ": " + Trim(run.err));
  return Status::Ok();
}

}  // namespace lakewatch
