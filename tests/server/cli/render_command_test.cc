#include "cli/render_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "cli/evaluate_command.h"
#include "cli/figures_command.h"
#include "cli/mission_command.h"
#include "render/colormap.h"
#include "render/image.h"

namespace lakewatch {
namespace {

template <typename F>
int Call(F command, const char* name, std::vector<const char*> args, std::string* err = nullptr) {
  args.insert(args.begin(), {"lakewatch", name});
  std::ostringstream o, e;
  const int code = command(static_cast<int>(args.size()), args.data(), o, e);
  if (err) *err = e.str();
  return code;
}

TEST(RenderCommand, EveryLayerOfARecordedEpisodeIsAPng) {
  const std::string base =
      (std::filesystem::temp_directory_path() / ("lakewatch_render_" + std::to_string(::getpid())))
          .string();
  const std::string episode = base + ".json";
  ASSERT_EQ(Call(MissionCommand, "mission", {"--json", episode.c_str(), "--quiet"}), 0);
  for (const char* layer :
       {"truth", "mean", "uncertainty", "knowledge", "redundancy", "trajectories"}) {
    const std::string png = base + "_" + layer + ".png";
    std::string err;
    ASSERT_EQ(Call(RenderCommand, "render",
                   {"--episode", episode.c_str(), "--layer", layer, "--size", "190x290", "--out",
                    png.c_str()},
                   &err),
              0)
        << err;
    std::ifstream in(png, std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    const Result<Image> image = DecodePng(bytes.str());
    ASSERT_TRUE(image.ok()) << layer;
    EXPECT_EQ(image.value().width, 190);
    EXPECT_EQ(image.value().height, 290);
    int land = 0;  // the lake's shore is drawn in the land colour
    for (int y = 0; y < 290; ++y)
      for (int x = 0; x < 190; ++x) land += image.value().at(x, y) == kLandColour;
    EXPECT_GT(land, 1000) << layer;
    std::filesystem::remove(png);
  }
  std::string err;
  // Earlier steps need per-step maps: refused without them, drawn with them, stacked.
  const std::string png = base + "_step.png";
  EXPECT_EQ(
      Call(RenderCommand, "render",
           {"--episode", episode.c_str(), "--layer", "mean", "--step", "3", "--out", png.c_str()},
           &err),
      2);
  EXPECT_NE(err.find("step 3 has no maps: record the mission with --step-maps"), std::string::npos)
      << err;
  ASSERT_EQ(Call(MissionCommand, "mission", {"--json", episode.c_str(), "--step-maps", "--quiet"}),
            0);
  EXPECT_EQ(Call(RenderCommand, "render",
                 {"--episode", episode.c_str(), "--layer", "uncertainty,trajectories", "--step",
                  "3", "--out", png.c_str()},
                 &err),
            0)
      << err;
  EXPECT_TRUE(std::filesystem::exists(png));
  std::filesystem::remove(png);
  EXPECT_EQ(
      Call(RenderCommand, "render",
           {"--episode", episode.c_str(), "--layer", "mean,truth", "--out", "/tmp/x.png"}, &err),
      2);
  EXPECT_NE(err.find("stack one layer with trajectories"), std::string::npos) << err;
  EXPECT_EQ(Call(RenderCommand, "render",
                 {"--episode", episode.c_str(), "--layer", "sky", "--out", "/tmp/x.png"}, &err),
            2);
  EXPECT_NE(err.find("\"sky\" is not a layer"), std::string::npos);
  EXPECT_EQ(Call(RenderCommand, "render",
                 {"--episode", episode.c_str(), "--size", "10", "--out", "/tmp/x.png"}, &err),
            2);
  EXPECT_NE(err.find("expected WxH"), std::string::npos);
  EXPECT_EQ(Call(RenderCommand, "render",
                 {"--episode", episode.c_str(), "--step", "999", "--out", "/tmp/x.png"}, &err),
            2);
  EXPECT_NE(err.find("step 999 is outside"), std::string::npos);
  std::filesystem::remove(episode);
}

// The column ranges in which `image` has land-coloured pixels, and each range's rows: one
// per map drawn (every built-in map has land on its border).
struct MapBox {
  int x0, x1, y0, y1;
};
std::vector<MapBox> LandBoxes(const Image& image) {
  std::vector<MapBox> boxes;
  for (int x = 0; x < image.width; ++x) {
    int y0 = image.height, y1 = -1;
    for (int y = 0; y < image.height; ++y)
      if (image.at(x, y) == kLandColour) y0 = std::min(y0, y), y1 = std::max(y1, y);
    if (y1 < 0) continue;
    if (boxes.empty() || boxes.back().x1 != x - 1) boxes.push_back({x, x, y0, y1});
    MapBox& b = boxes.back();
    b.x1 = x, b.y0 = std::min(b.y0, y0), b.y1 = std::max(b.y1, y1);
  }
  return boxes;
}

// Fig. 10's panels side by side: the last carries the colorbar, and its map is drawn at the
// same scale as the others', not squeezed by the bar.
TEST(FiguresCommand, PathsPanelsDrawTheirMapsAtOneScale) {
  const std::string base =
      (std::filesystem::temp_directory_path() / ("lakewatch_paths_" + std::to_string(::getpid())))
          .string();
  std::vector<std::string> episodes;
  for (const char* planner : {"random", "lawnmower", "pso"}) {
    episodes.push_back(base + "_" + planner + ".json");
    ASSERT_EQ(Call(MissionCommand, "mission",
                   {"--planner", planner, "--json", episodes.back().c_str(), "--quiet"}),
              0);
  }
  // Narrow panels, so that each map's width, not its height, sets its scale.
  const std::string list = episodes[0] + "," + episodes[1] + "," + episodes[2];
  std::string err;
  ASSERT_EQ(Call(FiguresCommand, "figures",
                 {"--paths", list.c_str(), "--out", base.c_str(), "--size", "600x500"}, &err),
            0)
      << err;
  std::ifstream in(base + "/paths.png", std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  const Result<Image> image = DecodePng(bytes.str());
  ASSERT_TRUE(image.ok());
  EXPECT_LE(image.value().width, 600);
  EXPECT_GE(image.value().width, 600 - 3);  // the panels' rounding
  EXPECT_EQ(image.value().height, 500);
  const std::vector<MapBox> boxes = LandBoxes(image.value());
  ASSERT_EQ(boxes.size(), 3u);
  for (const MapBox& b : boxes) {
    EXPECT_NEAR(b.x1 - b.x0, boxes[0].x1 - boxes[0].x0, 2);
    EXPECT_NEAR(b.y1 - b.y0, boxes[0].y1 - boxes[0].y0, 2);
    EXPECT_NEAR(b.y0, boxes[0].y0, 2);
  }
  for (const std::string& e : episodes) std::filesystem::remove(e);
  std::filesystem::remove_all(base);
}

TEST(FiguresCommand, ChartsForEveryFleetFromAnEvaluation) {
  const std::string base =
      (std::filesystem::temp_directory_path() / ("lakewatch_figures_" + std::to_string(::getpid())))
          .string();
  const std::string json = base + ".json";
  ASSERT_EQ(Call(EvaluateCommand, "evaluate",
                 {"--sds", "0.007,0.020,0.056,0.091", "--sds", "0.2,0.3", "--planners",
                  "random,pso", "--episodes", "3", "--json", json.c_str(), "--quiet"}),
            0);
  std::string err;
  ASSERT_EQ(Call(FiguresCommand, "figures",
                 {"--evaluation", json.c_str(), "--out", base.c_str(), "--size", "400x300"}, &err),
            0)
      << err;
  for (const char* name : {"rmse", "wrmse_peaks", "box_rmse", "box_return"})
    for (int k : {1, 2}) {
      const std::string png = base + "/" + name + "_" + std::to_string(k) + ".png";
      std::ifstream in(png, std::ios::binary);
      std::stringstream bytes;
      bytes << in.rdbuf();
      const Result<Image> image = DecodePng(bytes.str());
      ASSERT_TRUE(image.ok()) << png;
      EXPECT_EQ(image.value().width, 400);
      // Beside it the same chart as SVG, of the same size, and its data as CSV.
      std::ifstream svg(base + "/" + name + "_" + std::to_string(k) + ".svg");
      std::string first;
      std::getline(svg, first);
      EXPECT_NE(first.find("width=\"400\" height=\"300\""), std::string::npos) << first;
      std::ifstream csv(base + "/" + name + "_" + std::to_string(k) + ".csv");
      std::string header;
      std::getline(csv, header);
      const bool box = std::string(name).rfind("box_", 0) == 0;
      if (box) {
        EXPECT_EQ(header.substr(0, 6), "group,") << name;
      } else {
        EXPECT_EQ(header, "step,random,random ci95,pso,pso ci95") << name;
      }
    }
  EXPECT_EQ(Call(FiguresCommand, "figures",
                 {"--evaluation", "/nonexistent.json", "--out", base.c_str()}, &err),
            2);
  EXPECT_NE(err.find("/nonexistent.json: cannot open"), std::string::npos);
  std::filesystem::remove_all(base);
  std::filesystem::remove(json);
}

}  // namespace
}  // namespace lakewatch
