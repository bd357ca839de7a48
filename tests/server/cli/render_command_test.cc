#include "cli/render_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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
  EXPECT_NE(err.find("--step: 999 is outside"), std::string::npos);
  std::filesystem::remove(episode);
}

}  // namespace
}  // namespace lakewatch
