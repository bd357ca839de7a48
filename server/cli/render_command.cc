#include "cli/render_command.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "cli/flags.h"
#include "core/atomic_file.h"
#include "render/map_renderer.h"

namespace lakewatch {

namespace {
using nlohmann::json;

Status ParseSize(const std::string& text, int& w, int& h) {
  const size_t x = text.find('x');
  if (x == std::string::npos) return Status::Error("render: --size: expected WxH, e.g. 760x1160");
  try {
    w = std::stoi(text.substr(0, x));
    h = std::stoi(text.substr(x + 1));
  } catch (...) {
    return Status::Error("render: --size: expected WxH, e.g. 760x1160");
  }
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    return Status::Error("render: --size: " + text + " is outside 16..8192 on a side");
  return Status::Ok();
}
}  // namespace

int RenderCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("render",
                "Draws one layer of an episode written by `lakewatch mission --json` as a PNG:\n"
                "truth, mean, uncertainty, knowledge, redundancy (overlap of the influence\n"
                "discs) or trajectories (paths up to the step over the final GP mean).\n"
                "The episode file holds the GP maps of its last step only, so mean,\n"
                "uncertainty and knowledge are drawn at the last step.");
  flags.Add("episode", "FILE", "episode JSON from lakewatch mission --json");
  flags.Add("layer", "NAME", "truth|mean|uncertainty|knowledge|redundancy|trajectories",
            "trajectories");
  flags.Add("step", "K", "step to draw (trajectories, redundancy); default: the last");
  flags.Add("size", "WxH", "image size in pixels", "760x1160");
  flags.Add("out", "FILE.png", "where to write the PNG (atomically)");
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
  if (!flags.Has("episode") || !flags.Has("out"))
    return fail("render: --episode and --out are required");
  const std::string layer = flags.Get("layer");
  const std::set<std::string> layers = {"truth",     "mean",       "uncertainty",
                                        "knowledge", "redundancy", "trajectories"};
  if (!layers.count(layer)) return fail("render: --layer: \"" + layer + "\" is not a layer");
  int width = 0, height = 0;
  st = ParseSize(flags.Get("size"), width, height);
  if (!st.ok()) return fail(st.message());

  std::ifstream in(flags.Get("episode"));
  if (!in) return fail(flags.Get("episode") + ": cannot open episode file");
  json e;
  try {
    e = json::parse(in);
  } catch (const json::parse_error& ex) {
    return fail(flags.Get("episode") + ": invalid JSON: " + ex.what());
  }
  MapSnapshot s;
  FrameText text;
  int last = 0;
  try {
    const json& grid = e.at("map").at("grid");
    s.rows = static_cast<int>(grid.size());
    s.cols = static_cast<int>(grid.at(0).size());
    for (const json& row : grid)
      for (const json& v : row) s.water.push_back(v.get<int>() != 0);
    last = static_cast<int>(e.at("steps").size()) - 1;
    int step = last;
    if (flags.Has("step")) {
      const Result<int64_t> k = flags.GetInt("step", 0, last);
      if (!k.ok()) return fail(k.message());
      step = static_cast<int>(k.value());
    }
    s.sds = e.at("sds").get<std::vector<double>>();
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s | %s | step %d | RMSE %.4f",
                  e.at("map").at("name").get<std::string>().c_str(),
                  e.value("planner", std::string("?")).c_str(), step,
                  e["steps"][step]["metrics"]["rmse"].get<double>());
    text.title = buf;
    for (double sd : s.sds) {
      std::snprintf(buf, sizeof buf, "SD %.3f", sd);
      text.legend.push_back(buf);
    }
    const std::map<std::string, std::string> labels = {
        {"truth", "ground truth"},       {"mean", "GP mean"},
        {"uncertainty", "std / 0.19"},   {"knowledge", "knowledge"},
        {"redundancy", "overlap share"}, {"trajectories", "GP mean"}};
    text.colorbar_label = labels.at(layer);
    const size_t agents = s.sds.size();
    s.trajectories.assign(agents, {});
    if (layer == "trajectories")
      for (int t = 0; t <= step; ++t)
        for (size_t a = 0; a < agents; ++a) {
          const json& p = e["steps"][t]["positions"][a];
          s.trajectories[a].push_back({p[0].get<int>(), p[1].get<int>()});
        }
    if (layer == "truth") s.values = e.at("ground_truth").get<std::vector<double>>();
    if (layer == "mean" || layer == "trajectories")
      s.values = e.at("final").at("mean").get<std::vector<double>>();
    if (layer == "knowledge") s.values = e.at("final").at("knowledge").get<std::vector<double>>();
    if (layer == "uncertainty") {
      const double scale = e.at("config").at("gp").at("uncertainty_scale").get<double>();
      s.values = e.at("final").at("std").get<std::vector<double>>();
      for (double& v : s.values) v = std::clamp(v / scale, 0.0, 1.0);
    }
    if (layer == "redundancy") {
      // Number of active agents whose influence disc covers each cell, over the fleet size.
      const int radius = e.at("config").at("fleet").at("influence_radius").get<int>();
      s.values.assign(s.water.size(), 0.0);
      for (size_t a = 0; a < agents; ++a) {
        const json& p = e["steps"][step]["positions"][a];
        const int r0 = p[0].get<int>(), c0 = p[1].get<int>();
        for (int r = std::max(0, r0 - radius); r <= std::min(s.rows - 1, r0 + radius); ++r)
          for (int c = std::max(0, c0 - radius); c <= std::min(s.cols - 1, c0 + radius); ++c)
            if ((r - r0) * (r - r0) + (c - c0) * (c - c0) <= radius * radius)
              s.values[static_cast<size_t>(r) * s.cols + c] += 1.0 / agents;
      }
      s.colormap = &Colormap::Redundancy();
    }
  } catch (const json::exception& ex) {
    return fail(flags.Get("episode") + ": not an episode file: " + ex.what());
  }
  Result<OffscreenContext*> context = OffscreenContext::ForThisThread();
  if (!context.ok()) return fail(context.message());
  Result<Image> image = RenderFrame(*context.value(), s, text, width, height);
  if (!image.ok()) return fail(image.message());
  Result<std::string> png = EncodePng(image.value());
  if (!png.ok()) return fail(png.message());
  st = WriteFileAtomically(flags.Get("out"), png.value());
  if (!st.ok()) return fail(st.message());
  out << "wrote " << flags.Get("out") << " (" << layer << ", " << width << "x" << height << ")\n";
  return 0;
}

}  // namespace lakewatch
