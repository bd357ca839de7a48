#include "cli/figures_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/flags.h"
#include "core/atomic_file.h"
#include "render/chart.h"

namespace lakewatch {

int FiguresCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("figures",
                "Draws, for every fleet of an evaluation (lakewatch evaluate --json), the\n"
                "paper's charts as PNG: RMSE and weighted peak RMSE over the steps with a 95%\n"
                "band per planner (rmse_K.png, wrmse_peaks_K.png), and box plots of RMSE at\n"
                "100% and of the accumulated reward (box_rmse_K.png, box_return_K.png).");
  flags.Add("evaluation", "FILE", "evaluation JSON from lakewatch evaluate --json");
  flags.Add("out", "DIR", "folder for the PNGs (created)");
  flags.Add("size", "WxH", "image size", "900x600");
  Status st = flags.Parse(argc, argv, 2);
  auto fail = [&](const std::string& m) {
    err << "lakewatch: " << m << "\n";
    return 2;
  };
  if (!st.ok()) return fail(st.message());
  if (flags.help_requested()) {
    out << flags.Usage();
    return 0;
  }
  if (!flags.Has("evaluation") || !flags.Has("out"))
    return fail("figures: --evaluation and --out are required");
  int width = 0, height = 0;
  if (std::sscanf(flags.Get("size").c_str(), "%dx%d", &width, &height) != 2 || width < 200 ||
      height < 150 || width > 8192 || height > 8192)
    return fail("figures: --size: expected WxH, at least 200x150");
  std::ifstream in(flags.Get("evaluation"));
  if (!in) return fail(flags.Get("evaluation") + ": cannot open evaluation file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    return fail(flags.Get("evaluation") + ": invalid JSON: " + e.what());
  }
  std::error_code ec;
  std::filesystem::create_directories(flags.Get("out"), ec);
  if (ec) return fail(flags.Get("out") + ": cannot create: " + ec.message());
  Result<OffscreenContext*> context = OffscreenContext::ForThisThread();
  if (!context.ok()) return fail(context.message());

  int written = 0;
  try {
    const nlohmann::json& sets = j.at("sd_sets");
    for (size_t k = 0; k < sets.size(); ++k) {
      std::string agents;
      for (const nlohmann::json& sd : sets[k]) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%s%.3f", agents.empty() ? "" : ", ", sd.get<double>());
        agents += buf;
      }
      std::vector<const nlohmann::json*> groups;
      for (const nlohmann::json& r : j.at("results"))
        if (r.at("sds") == sets[k]) groups.push_back(&r);
      auto save = [&](const std::string& name, const Result<Image>& image) -> Status {
        if (!image.ok()) return image.status();
        Result<std::string> png = EncodePng(image.value());
        if (!png.ok()) return png.status();
        ++written;
        return WriteFileAtomically(
            flags.Get("out") + "/" + name + "_" + std::to_string(k + 1) + ".png", png.value());
      };
      for (const char* metric : {"rmse", "wrmse_peaks"}) {
        LineChart chart;
        chart.title = std::string(metric == std::string("rmse") ? "RMSE" : "weighted peak RMSE") +
                      " over the episode, SDs [" + agents + "]";
        chart.x_label = "step";
        chart.y_label = metric == std::string("rmse") ? "RMSE" : "wRMSE peaks";
        for (const nlohmann::json* r : groups)
          chart.series.push_back(
              {r->at("planner").get<std::string>(),
               r->at("series").at(metric).at("mean").get<std::vector<double>>(),
               r->at("series").at(metric).at("ci95").get<std::vector<double>>()});
        st = save(metric, RenderLineChart(*context.value(), chart, width, height));
        if (!st.ok()) return fail(st.message());
      }
      for (const auto& [key, label] :
           {std::pair<std::string, std::string>{"rmse_100", "RMSE at 100%"},
            {"return", "accumulated reward"}}) {
        BoxChart chart;
        chart.title = label + ", SDs [" + agents + "]";
        chart.y_label = label;
        for (const nlohmann::json* r : groups)
          chart.groups.push_back({r->at("planner").get<std::string>(),
                                  r->at("per_episode").at(key).get<std::vector<double>>()});
        st = save(key == "rmse_100" ? "box_rmse" : "box_return",
                  RenderBoxChart(*context.value(), chart, width, height));
        if (!st.ok()) return fail(st.message());
      }
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(flags.Get("evaluation") + ": not an evaluation file (" + e.what() + ")");
  }
  out << "wrote " << written << " figures to " << flags.Get("out") << "\n";
  return 0;
}

}  // namespace lakewatch
