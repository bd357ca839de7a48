#include "cli/figures_command.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/flags.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "evaluation/evaluation_json.h"
#include "render/figure_set.h"

namespace lakewatch {

int FiguresCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("figures",
                "Draws, for every fleet of an evaluation (lakewatch evaluate --json), the\n"
                "paper's charts as PNG: RMSE and weighted peak RMSE over the steps with a 95%\n"
                "band per planner (rmse_K.png, wrmse_peaks_K.png), and box plots of RMSE at\n"
                "100% and of the accumulated reward (box_rmse_K.png, box_return_K.png);\n"
                "the paths of several missions side by side; a training run's curves. Each\n"
                "chart also as NAME.svg (the same drawing) and NAME.csv (the data it draws).");
  flags.Add("evaluation", "FILE", "evaluation JSON from lakewatch evaluate --json");
  flags.Add("paths", "A.json,B.json,...",
            "episode files (lakewatch mission --json) drawn side by side as paths.png (Fig. 7)");
  flags.Add("training", "DIR",
            "a lakewatch train folder: training_return.png, training_loss.png, "
            "training_schedules.png, training_eval.png");
  flags.Add("out", "DIR", "folder for the figures (created)");
  flags.Add("size", "WxH", "image size", "900x600");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  auto fail = [&](const std::string& m) {
    err << "lakewatch: " << m << "\n";
    return 2;
  };
  Status st = Status::Ok();
  if (!flags.Has("out") ||
      !(flags.Has("evaluation") || flags.Has("paths") || flags.Has("training")))
    return fail("figures: --out and one of --evaluation, --paths, --training are required");
  int width = 0, height = 0;
  if (std::sscanf(flags.Get("size").c_str(), "%dx%d", &width, &height) != 2 || width < 200 ||
      height < 150 || width > 8192 || height > 8192)
    return fail("figures: --size: expected WxH, at least 200x150");
  std::error_code ec;
  std::filesystem::create_directories(flags.Get("out"), ec);
  if (ec) return fail(flags.Get("out") + ": cannot create: " + ec.message());
  Result<OffscreenContext*> context = OffscreenContext::ForThisThread();
  if (!context.ok()) return fail(context.message());

  int written = 0;
  // Each figure as NAME.png, and NAME.svg and NAME.csv where it has them.
  auto write = [&](const Figure& figure) -> Status {
    if (!figure.image.ok()) return figure.image.status();
    Result<std::string> png = EncodePng(figure.image.value());
    if (!png.ok()) return png.status();
    const std::string path = flags.Get("out") + "/" + figure.name;
    LW_RETURN_IF_ERROR(WriteFileAtomically(path + ".png", png.value()));
    if (!figure.svg.empty()) LW_RETURN_IF_ERROR(WriteFileAtomically(path + ".svg", figure.svg));
    if (!figure.csv.empty()) LW_RETURN_IF_ERROR(WriteFileAtomically(path + ".csv", figure.csv));
    ++written;
    return Status::Ok();
  };
  if (flags.Has("paths")) {
    st = DrawPathsFigure(flags.Get("paths"), *context.value(), width, height, write);
    if (!st.ok()) return fail(st.message());
  }
  if (flags.Has("training")) {
    st = DrawTrainingFigures(flags.Get("training"), *context.value(), width, height, write);
    if (!st.ok()) return fail(st.message());
  }
  if (flags.Has("evaluation")) {
    Result<nlohmann::json> read = ReadJsonFile(flags.Get("evaluation"), "evaluation");
    if (!read.ok()) return fail(read.message());
    Result<EvaluationResult> evaluation = EvaluationFromJson(read.value(), flags.Get("evaluation"));
    if (!evaluation.ok()) return fail(evaluation.message());
    st = DrawEvaluationFigures(evaluation.value(), *context.value(), width, height, write);
    if (!st.ok()) return fail(flags.Get("evaluation") + ": " + st.message());
  }
  out << "wrote " << written << (written == 1 ? " figure" : " figures") << " to "
      << flags.Get("out") << "\n";
  return 0;
}

}  // namespace lakewatch
