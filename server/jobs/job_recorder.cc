#include "jobs/job_recorder.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "api/api_json.h"
#include "common/service_support.h"
#include "core/atomic_file.h"
#include "render/image.h"

namespace lakewatch {

namespace fs = std::filesystem;

void JobRecorder::ReportIfFailed(const std::string& id, const std::string& what, const Status& st) {
  if (!st.ok())
    std::fprintf(stderr, "lakewatch: job %s: could not record %s: %s\n", id.c_str(), what.c_str(),
                 st.message().c_str());
}

void JobRecorder::SetState(const std::string& id, JobState state, const std::string& reason) {
  ReportIfFailed(id, std::string("its state ") + NameOf(state), store_.SetState(id, state, reason));
  publisher_.Publish("jobs/" + id, JobStateMessage(id, state, reason));
}

void JobRecorder::SetReason(const std::string& id, JobState state, const std::string& reason) {
  ReportIfFailed(id, "its reason", store_.SetReason(id, reason));
  publisher_.Publish("jobs/" + id, JobStateMessage(id, state, reason));
}

void JobRecorder::Progress(const std::string& id, int64_t done, int64_t total, double started,
                           bool force) {
  const double now = WallClockSeconds();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    double& last = last_progress_[id];
    if (!force && now - last < 0.25) return;
    last = now;
  }
  ReportIfFailed(id, "its progress", store_.SetProgress(id, done, total));
  publisher_.Publish("jobs/" + id,
                     JobProgressMessage(id, done, total, PaceOf(done, total, started, now)));
}

void JobRecorder::Forget(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_progress_.erase(id);
}

void JobRecorder::Event(const std::string& id, const std::string& kind,
                        const std::string& body_json) {
  ReportIfFailed(id, "a " + kind + " event", store_.AddEvent(id, kind, body_json));
  publisher_.Publish("jobs/" + id, JobEventMessage(id, kind, body_json));
}

void JobRecorder::Log(const std::string& id, const std::string& line) {
  Event(id, "log", nlohmann::json{{"line", line}}.dump());
}

void JobRecorder::Metric(const std::string& id, const JobMetric& metric) {
  Event(id, "metric", ToJson(metric).dump());
}

Status JobRecorder::SetResult(const std::string& id, const std::string& result_json) {
  return store_.SetResult(id, result_json);
}

Status JobRecorder::AddArtifact(const std::string& id, const std::string& name,
                                const std::string& path, const std::string& content_type) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (ec) return Status::Ok();
  return store_.AddArtifact(id, name, path, content_type, static_cast<int64_t>(bytes));
}

void JobRecorder::AddFigures(
    const std::string& id, const std::string& dir,
    const std::function<Status(OffscreenContext&, const FigureWriter&)>& draw) {
  Result<OffscreenContext*> context = OffscreenContext::ForThisThread();
  if (!context.ok()) {
    Log(id, "no figures: " + context.message());
    return;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  // Each figure as NAME.png, beside it NAME.svg and NAME.csv where it has them.
  auto add = [&](const std::string& file, const std::string& bytes, const char* type) {
    const std::string path = dir + "/" + file;
    LW_RETURN_IF_ERROR(WriteFileAtomically(path, bytes));
    return AddArtifact(id, file, path, type);
  };
  Status st = draw(*context.value(), [&](const Figure& figure) {
    if (!figure.image.ok()) return figure.image.status();
    Result<std::string> png = EncodePng(figure.image.value());
    if (!png.ok()) return png.status();
    LW_RETURN_IF_ERROR(add(figure.name + ".png", png.value(), "image/png"));
    if (!figure.svg.empty())
      LW_RETURN_IF_ERROR(add(figure.name + ".svg", figure.svg, "image/svg+xml"));
    if (!figure.csv.empty()) LW_RETURN_IF_ERROR(add(figure.name + ".csv", figure.csv, "text/csv"));
    return Status::Ok();
  });
  if (!st.ok()) Log(id, "figures: " + st.message());
}

}  // namespace lakewatch
