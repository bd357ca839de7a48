// What a running job writes, as it happens: its state, progress, log lines, metrics, result
// and files, each stored (job_store.h) and sent to the job's WebSocket topic. Shared by the
// local runs (job_runs.cc) and the cluster runs (cluster_runs.cc).
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <string>

#include "api/job_types.h"
#include "common/publisher.h"
#include "jobs/job_store.h"
#include "render/figure_set.h"

namespace lakewatch {

class JobRecorder {
 public:
  JobRecorder(JobStore& store, Publisher& publisher) : store_(store), publisher_(publisher) {}

  // Stored and streamed. A write that fails is reported on stderr, not returned: these are
  // also the way out of a failed job, and the stream still carries them.
  void SetState(const std::string& id, JobState state, const std::string& reason);
  // A waiting job's reason (Slurm's queue), with its unchanged state.
  void SetReason(const std::string& id, JobState state, const std::string& reason);
  // At most four writes a second unless `force` (an evaluation ends many episodes a second).
  void Progress(const std::string& id, int64_t done, int64_t total, double started, bool force);
  void Log(const std::string& id, const std::string& line);
  void Metric(const std::string& id, const JobMetric& metric);
  // The job ended: its progress clock goes.
  void Forget(const std::string& id);

  // Failures returned: a job whose results cannot be kept has failed.
  Status SetResult(const std::string& id, const std::string& result_json);
  // A file not written (no evaluation ran, say) is not offered: Ok.
  Status AddArtifact(const std::string& id, const std::string& name, const std::string& path,
                     const std::string& content_type);
  // Figures drawn into `dir`, each PNG (and its SVG and CSV) an artifact. A courtesy of a
  // finished job: a renderer that cannot start, or a figure that fails, is logged.
  void AddFigures(const std::string& id, const std::string& dir,
                  const std::function<Status(OffscreenContext&, const FigureWriter&)>& draw);

 private:
  void Event(const std::string& id, const std::string& kind, const std::string& body_json);
  static void ReportIfFailed(const std::string& id, const std::string& what, const Status& st);

  JobStore& store_;
  Publisher& publisher_;
  std::mutex mutex_;
  std::map<std::string, double> last_progress_;
};

}  // namespace lakewatch
