// The paper's figure sets, for the figures command and the server's jobs: an evaluation's
// metric curves with 95% bands and box plots per fleet (Figs. 8, 9), the paths of several
// missions side by side (Fig. 7), and a training run's curves. Each figure goes to
// `write(figure)` as its PNG's pixels, its SVG and the CSV of its data: the caller decides
// where they land.
#pragma once

#include <functional>
#include <string>

#include "core/status.h"
#include "evaluation/evaluation.h"
#include "render/image.h"
#include "render/offscreen_context.h"

namespace lakewatch {

// One figure as each of its downloads has it; svg and csv are empty where a figure has none
// (the paths figure is pixels only).
struct Figure {
  std::string name;
  Result<Image> image;
  std::string svg, csv;
};
using FigureWriter = std::function<Status(const Figure& figure)>;

// rmse_K, wrmse_peaks_K, box_rmse_K, box_return_K for every fleet K (1-based) of an
// evaluation (its groups: lakewatch evaluate --json, a merge, a job).
Status DrawEvaluationFigures(const EvaluationResult& evaluation, OffscreenContext& context,
                             int width, int height, const FigureWriter& write);
// paths: the episode files (comma-separated) side by side.
Status DrawPathsFigure(const std::string& list, OffscreenContext& context, int width, int height,
                       const FigureWriter& write);
// training_return, training_loss, training_schedules, training_eval (if evaluated) from a
// training folder's log.csv and eval.csv.
Status DrawTrainingFigures(const std::string& dir, OffscreenContext& context, int width, int height,
                           const FigureWriter& write);

}  // namespace lakewatch
