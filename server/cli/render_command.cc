#include "cli/render_command.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/flags.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "render/episode_frame.h"
#include "render/episode_frame_json.h"
#include "render/map_renderer.h"

namespace lakewatch {

namespace {
using nlohmann::json;

Status ParseSize(const std::string& text, int& w, int& h) {
  const size_t x = text.find('x');
  if (x == std::string::npos)
    return Status::InvalidArgument("render: --size: expected WxH, e.g. 760x1160");
  try {
    w = std::stoi(text.substr(0, x));
    h = std::stoi(text.substr(x + 1));
  } catch (...) {
    return Status::InvalidArgument("render: --size: expected WxH, e.g. 760x1160");
  }
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    return Status::InvalidArgument("render: --size: " + text + " is outside 16..8192 on a side");
  return Status::Ok();
}
}  // namespace

int RenderCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("render",
                "Draws one layer of an episode written by `lakewatch mission --json` as a PNG:\n"
                "truth, mean, uncertainty, knowledge, redundancy (overlap of the influence\n"
                "discs) or trajectories (paths up to the step over the GP mean); L,trajectories\n"
                "stacks the paths over layer L. GP maps at steps before the last need the\n"
                "mission recorded with --step-maps.");
  flags.Add("episode", "FILE", "episode JSON from lakewatch mission --json");
  flags.Add("layer", "NAME",
            "truth|mean|uncertainty|knowledge|redundancy|trajectories, or L,trajectories",
            "trajectories");
  flags.Add("step", "K", "step to draw (trajectories, redundancy); default: the last");
  flags.Add("size", "WxH", "image size in pixels", "760x1160");
  flags.Add("out", "FILE.png", "where to write the PNG (atomically)");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  auto fail = [&](const std::string& m) {
    err << "lakewatch: " << m << "\n";
    return 2;
  };
  Status st = Status::Ok();
  if (!flags.Has("episode") || !flags.Has("out"))
    return fail("render: --episode and --out are required");
  const std::string layer = flags.Get("layer");
  int width = 0, height = 0;
  st = ParseSize(flags.Get("size"), width, height);
  if (!st.ok()) return fail(st.message());

  Result<json> read = ReadJsonFile(flags.Get("episode"), "episode");
  if (!read.ok()) return fail(read.message());
  const json& e = read.value();
  int step = -1;
  if (flags.Has("step")) {
    const Result<int64_t> k = flags.GetInt("step", 0, 1000000);
    if (!k.ok()) return fail(k.message());
    step = static_cast<int>(k.value());
  }
  const Result<FrameRequest> request = ParseFrameRequest(layer);
  if (!request.ok()) return fail("render: --layer: " + request.message());
  Result<EpisodeFrame> frame = FrameFromEpisode(e, request.value(), step, flags.Get("episode"));
  if (!frame.ok()) return fail(frame.message());
  const MapSnapshot& s = frame.value().snapshot;
  const FrameText& text = frame.value().text;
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
