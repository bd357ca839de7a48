#include "render/figure_set.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/json_file.h"
#include "render/chart.h"
#include "render/episode_frame.h"
#include "render/episode_frame_json.h"
#include "render/figure_export.h"

namespace lakewatch {

namespace {

// Reads a CSV written by lakewatch train: the header's names and the numeric rows.
Status ReadCsv(const std::string& path, std::vector<std::string>& names,
               std::vector<std::vector<double>>& columns) {
  std::ifstream in(path);
  if (!in) return Status::InvalidArgument(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) return Status::InvalidArgument(path + ": empty");
  std::stringstream header(line);
  for (std::string n; std::getline(header, n, ',');) names.push_back(n);
  columns.assign(names.size(), {});
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    std::stringstream fields(line);
    size_t c = 0;
    for (std::string v; std::getline(fields, v, ',') && c < names.size(); ++c) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (end == v.c_str())
        return Status::InvalidArgument(path + ":" + std::to_string(row) + ": not a number");
      columns[c].push_back(x);
    }
  }
  return Status::Ok();
}

std::vector<double> Column(const std::vector<std::string>& names,
                           const std::vector<std::vector<double>>& columns,
                           const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? std::vector<double>{} : columns[it - names.begin()];
}

// A moving average over the last `window` values.
std::vector<double> Smooth(const std::vector<double>& v, size_t window) {
  std::vector<double> out(v.size());
  double sum = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    sum += v[i];
    if (i >= window) sum -= v[i - window];
    out[i] = sum / static_cast<double>(std::min(i + 1, window));
  }
  return out;
}

// A chart as its three downloads; the SVG and CSV fail only where the PNG does (the same
// checks), and the PNG's error is the one reported.
Figure LineFigure(const std::string& name, OffscreenContext& context, const LineChart& chart,
                  int width, int height) {
  Result<std::string> svg = LineChartSvg(chart, width, height);
  Result<std::string> csv = LineChartCsv(chart);
  return {name, RenderLineChart(context, chart, width, height), svg.ok() ? svg.take() : "",
          csv.ok() ? csv.take() : ""};
}

Figure BoxFigure(const std::string& name, OffscreenContext& context, const BoxChart& chart,
                 int width, int height) {
  Result<std::string> svg = BoxChartSvg(chart, width, height);
  return {name, RenderBoxChart(context, chart, width, height), svg.ok() ? svg.take() : "",
          BoxChartCsv(chart)};
}

}  // namespace

// Fig. 7: one frame per episode file, side by side, each titled by its planner.
Status DrawPathsFigure(const std::string& list, OffscreenContext& context, int width, int height,
                       const FigureWriter& write) {
  std::vector<std::string> files;
  std::stringstream ss(list);
  for (std::string f; std::getline(ss, f, ',');)
    if (!f.empty()) files.push_back(f);
  if (files.empty() || files.size() > 8)
    return Status::InvalidArgument("figures: --paths takes 1 to 8 files");
  // Only the last panel carries the colorbar: it is wider by the bar, and every panel
  // shares one text size, so that the maps side by side are drawn at one scale.
  const int n = static_cast<int>(files.size());
  const int text_size = FrameTextSize(width / n, height);
  const int extra = ColorbarExtraWidth(text_size);
  const int panel = (width - extra) / n;
  Image all;
  all.width = panel * n + extra;
  all.height = height;
  all.rgb.assign(static_cast<size_t>(all.width) * all.height * 3, 255);
  for (size_t k = 0; k < files.size(); ++k) {
    Result<nlohmann::json> read = ReadJsonFile(files[k], "episode");
    if (!read.ok()) return read.status();
    const nlohmann::json& e = read.value();
    Result<EpisodeFrame> frame =
        FrameFromEpisode(e, FrameRequest{FrameLayer::kMean, true}, -1, files[k]);
    if (!frame.ok()) return frame.status();
    char title[96];
    std::snprintf(title, sizeof title, "%s: RMSE %.4f",
                  e.value("planner", std::string("?")).c_str(),
                  e["steps"].back()["metrics"]["rmse"].get<double>());
    frame.value().text.title = title;
    const bool last = k + 1 == files.size();
    if (!last) frame.value().text.colorbar_label.clear();
    frame.value().text.text_size = text_size;
    const int w = last ? panel + extra : panel;
    Result<Image> img = RenderFrame(context, frame.value().snapshot, frame.value().text, w, height);
    if (!img.ok()) return img.status();
    for (int y = 0; y < height; ++y)
      std::copy_n(&img.value().rgb[static_cast<size_t>(y) * w * 3], w * 3,
                  &all.rgb[(static_cast<size_t>(y) * all.width + k * panel) * 3]);
  }
  return write({"paths", all, "", ""});
}

Status DrawTrainingFigures(const std::string& dir, OffscreenContext& context, int width, int height,
                           const FigureWriter& write) {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  Status st = ReadCsv(dir + "/log.csv", names, columns);
  if (!st.ok()) return st;
  const std::vector<double> ret = Column(names, columns, "return");
  if (ret.empty()) return Status::InvalidArgument(dir + "/log.csv: no episodes yet");
  const size_t window = std::max<size_t>(1, ret.size() / 50);
  const std::vector<double> episodes = Column(names, columns, "episode");
  st = write(LineFigure("training_return", context,
                        {"episodic return (mean reward over agents, summed)",
                         "episode",
                         "return",
                         {{"per episode", ret, {}}, {"moving average", Smooth(ret, window), {}}},
                         episodes},
                        width, height));
  if (!st.ok()) return st;
  const std::vector<double> loss = Column(names, columns, "loss");
  st = write(LineFigure("training_loss", context,
                        {"mean TD loss per episode",
                         "episode",
                         "loss",
                         {{"loss", Smooth(loss, window), {}}},
                         episodes},
                        width, height));
  if (!st.ok()) return st;
  st = write(LineFigure("training_schedules", context,
                        {"exploration and importance sampling",
                         "episode",
                         "value",
                         {{"epsilon", Column(names, columns, "epsilon"), {}},
                          {"beta", Column(names, columns, "beta"), {}}},
                         episodes},
                        width, height));
  if (!st.ok()) return st;
  std::vector<std::string> enames;
  std::vector<std::vector<double>> ecols;
  if (ReadCsv(dir + "/eval.csv", enames, ecols).ok() && !Column(enames, ecols, "rmse_100").empty())
    return write(LineFigure("training_eval", context,
                            {"greedy evaluation on held-out episodes",
                             "training episode",
                             "error at 100%",
                             {{"RMSE", Column(enames, ecols, "rmse_100"), {}},
                              {"wRMSE peaks", Column(enames, ecols, "wrmse_peaks_100"), {}}},
                             Column(enames, ecols, "episode")},
                            width, height));
  return Status::Ok();
}

Status DrawEvaluationFigures(const EvaluationResult& evaluation, OffscreenContext& context,
                             int width, int height, const FigureWriter& write) {
  const std::vector<std::vector<double>>& sets = evaluation.sd_sets;
  for (size_t k = 0; k < sets.size(); ++k) {
    std::string agents;
    for (double sd : sets[k]) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%s%.3f", agents.empty() ? "" : ", ", sd);
      agents += buf;
    }
    std::vector<const GroupSummary*> groups;
    for (const GroupSummary& g : evaluation.groups)
      if (g.sds == sets[k]) groups.push_back(&g);
    const std::string fleet = "_" + std::to_string(k + 1);
    for (const std::string metric : {"rmse", "wrmse_peaks"}) {
      LineChart chart;
      chart.title = std::string(metric == "rmse" ? "RMSE" : "weighted peak RMSE") +
                    " over the episode, SDs [" + agents + "]";
      chart.x_label = "step";
      chart.y_label = metric == "rmse" ? "RMSE" : "wRMSE peaks";
      for (const GroupSummary* g : groups) {
        const auto series = g->series.find(metric);
        if (series == g->series.end())
          return Status::InvalidArgument("evaluation: " + g->planner + " has no " + metric +
                                         " series");
        std::vector<double> mean, ci;
        for (const MeanCi& m : series->second) mean.push_back(m.mean), ci.push_back(m.ci95);
        chart.series.push_back({g->planner, mean, ci});
      }
      LW_RETURN_IF_ERROR(write(LineFigure(metric + fleet, context, chart, width, height)));
    }
    for (const auto& [key, label] :
         {std::pair<std::string, std::string>{"rmse_100", "RMSE at 100%"},
          {"return", "accumulated reward"}}) {
      BoxChart chart;
      chart.title = label + ", SDs [" + agents + "]";
      chart.y_label = label;
      for (const GroupSummary* g : groups) {
        const auto values = g->per_episode.find(key);
        if (values == g->per_episode.end())
          return Status::InvalidArgument("evaluation: " + g->planner + " has no per-episode " +
                                         key);
        chart.groups.push_back({g->planner, values->second});
      }
      LW_RETURN_IF_ERROR(write(BoxFigure((key == "rmse_100" ? "box_rmse" : "box_return") + fleet,
                                         context, chart, width, height)));
    }
  }
  return Status::Ok();
}

}  // namespace lakewatch
