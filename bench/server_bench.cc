// The dashboard server's streaming speed: a mission run to its end while a WebSocket
// subscriber receives every step (issue target: >= 100 steps/s), against the same
// mission stepped in process with no server (the baseline, same run). Each iteration
// is a whole mission: create (POST), subscribe, run (POST), until the last step arrives.
#include <benchmark/benchmark.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/config_json.h"
#include "core/episode_record_json.h"
#include "core/map_json.h"
#include "core/map_library.h"
#include "core/scenario.h"
#include "http/api_server.h"
#include "planners/planner_factory.h"
#include "planners/run_episode.h"
#include "render/episode_frame.h"
#include "render/episode_frame_json.h"
#include "render/map_renderer.h"
#include "render/offscreen_context.h"

// Last: <httplib.h> pulls in <resolv.h> (see server/http/api_server.cc).
#include <httplib.h>

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

namespace lakewatch {
namespace {

using nlohmann::json;
using WsClient = websocketpp::client<websocketpp::config::asio_client>;

const char* kMission = R"({"planner": "random", "seed": 3})";

void BM_MissionStreamedToWebSocket(benchmark::State& state) {
  ServerOptions options;
  options.port = 0;
  options.ws_port = 0;
  options.data_dir = (std::filesystem::temp_directory_path() / "lakewatch_bench_server").string();
  std::filesystem::remove_all(options.data_dir);
  std::unique_ptr<ApiServer> server = ApiServer::Start(options).take();
  httplib::Client http("127.0.0.1", server->port());
  int64_t steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto created = http.Post("/api/v1/missions", kMission, "application/json");
    const std::string id = json::parse(created->body)["id"];
    WsClient ws;
    ws.clear_access_channels(websocketpp::log::alevel::all);
    ws.clear_error_channels(websocketpp::log::elevel::all);
    ws.init_asio();
    std::mutex mutex;
    std::condition_variable cv;
    bool open = false, done = false;
    int received = 0;
    ws.set_open_handler([&](websocketpp::connection_hdl) {
      std::lock_guard<std::mutex> lock(mutex);
      open = true;
      cv.notify_all();
    });
    ws.set_message_handler([&](websocketpp::connection_hdl, WsClient::message_ptr m) {
      const json j = json::parse(m->get_payload());
      std::lock_guard<std::mutex> lock(mutex);
      ++received;
      if (j["done"].get<bool>()) done = true;
      cv.notify_all();
    });
    websocketpp::lib::error_code ec;
    ws.connect(ws.get_connection(
        "ws://127.0.0.1:" + std::to_string(server->ws_port()) + "/missions/" + id, ec));
    std::thread loop([&] { ws.run(); });
    {
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait(lock, [&] { return open; });
    }
    state.ResumeTiming();
    http.Post(("/api/v1/missions/" + id + "/run").c_str(), "{}", "application/json");
    {
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait(lock, [&] { return done; });
    }
    state.PauseTiming();
    steps += received - 1;  // step 0 came with the subscription
    ws.stop();
    loop.join();
    state.ResumeTiming();
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  server.reset();
  std::filesystem::remove_all(options.data_dir);
}
BENCHMARK(BM_MissionStreamedToWebSocket)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MissionSteppedInProcess(benchmark::State& state) {
  EnvironmentConfig config;
  config.seed = 3;
  Scenario scenario = Scenario::Create(config, LoadBuiltinMap("ypacarai").take()).take();
  int64_t steps = 0;
  for (auto _ : state) {
    Episode episode(scenario, 0);
    std::unique_ptr<Planner> planner = MakePlanner("random", config).take();
    const EpisodeRecord r = RunEpisodeToEnd(episode, *planner, {}, /*with_maps=*/true);
    steps += static_cast<int64_t>(r.steps.size()) - 1;
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MissionSteppedInProcess)->Unit(benchmark::kMillisecond)->UseRealTime();

// GET .../frames/40/mean.png of a finished mission over loopback: rendered on every request
// (--frame-cache-mb 0, the baseline), a cache hit, and If-None-Match answered 304.
enum class FrameAsk { kRendered, kCacheHit, kNotModified };
void BM_FrameRequest(benchmark::State& state, FrameAsk kind) {
  ServerOptions options;
  options.port = 0;
  options.ws_port = 0;
  options.frame_cache_bytes = kind == FrameAsk::kRendered ? 0 : size_t{64} << 20;
  options.data_dir = (std::filesystem::temp_directory_path() / "lakewatch_bench_frames").string();
  std::filesystem::remove_all(options.data_dir);
  std::unique_ptr<ApiServer> server = ApiServer::Start(options).take();
  httplib::Client http("127.0.0.1", server->port());
  const std::string id =
      json::parse(http.Post("/api/v1/missions", kMission, "application/json")->body)["id"];
  http.Post(("/api/v1/missions/" + id + "/run").c_str(), "{}", "application/json");
  while (json::parse(http.Get(("/api/v1/missions/" + id).c_str())->body)["state"] != "FINISHED")
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string path = "/api/v1/missions/" + id + "/frames/40/mean.png";
  // Every HTTP worker thread makes its own OSMesa context, whose first frame compiles the
  // shaders (about 50 ms): warm them all so that the loop measures the steady state.
  for (int k = 0; k < 64; ++k) http.Get(path.c_str());
  const auto first = http.Get(path.c_str());
  const httplib::Headers conditional = {{"If-None-Match", first->get_header_value("ETag")}};
  for (auto _ : state) {
    const auto r = kind == FrameAsk::kNotModified ? http.Get(path.c_str(), conditional)
                                                  : http.Get(path.c_str());
    if (!r || r->status != (kind == FrameAsk::kNotModified ? 304 : 200))
      state.SkipWithError("unexpected answer");
    benchmark::DoNotOptimize(r->body.size());
  }
  server->Stop();
  std::filesystem::remove_all(options.data_dir);
}
BENCHMARK_CAPTURE(BM_FrameRequest, rendered_every_time, FrameAsk::kRendered)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FrameRequest, cache_hit, FrameAsk::kCacheHit)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FrameRequest, not_modified_304, FrameAsk::kNotModified)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The frame of step 40 prepared and drawn in process, two ways in the same run: the
// episode serialized to JSON up to step 40 (maps on step 40 only) and read back — how the
// server prepared a frame before it drew from the typed record — and the typed record
// drawn directly (BuildFrame, the server's path).
enum class FramePath { kSerializedEpisode, kTypedRecord };
void BM_FrameOfStep40(benchmark::State& state, FramePath path) {
  EnvironmentConfig config;
  config.seed = 3;
  const GridMap map = LoadBuiltinMap("ypacarai").take();
  Scenario scenario = Scenario::Create(config, map).take();
  Episode episode(scenario, 0);
  std::unique_ptr<Planner> planner = MakePlanner("random", config).take();
  const EpisodeRecord record = RunEpisodeToEnd(episode, *planner, {}, /*with_maps=*/true);
  const int t = 40;
  const FrameRequest request{FrameLayer::kMean, false};
  OffscreenContext* context = OffscreenContext::ForThisThread().take();
  for (auto _ : state) {
    Result<EpisodeFrame> frame = Status::Internal("not drawn");
    if (path == FramePath::kSerializedEpisode) {
      json steps = json::array();
      for (int k = 0; k <= t; ++k) steps.push_back(StepToJson(record.steps[k], k == t));
      const json source = {{"config", ToJson(record.config)},
                           {"planner", record.planner},
                           {"map", MapToJson(map)},
                           {"sds", record.sds},
                           {"ground_truth", record.ground_truth},
                           {"steps", std::move(steps)}};
      frame = FrameFromEpisode(source, request, -1, "episode");
    } else {
      frame = BuildFrame(FrameSource(map, record, t), request);
    }
    if (!frame.ok()) state.SkipWithError(frame.message().c_str());
    Result<Image> image =
        RenderFrame(*context, frame.value().snapshot, frame.value().text, 380, 580);
    benchmark::DoNotOptimize(EncodePng(image.value()).value().size());
  }
}
BENCHMARK_CAPTURE(BM_FrameOfStep40, serialized_episode_before, FramePath::kSerializedEpisode)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FrameOfStep40, typed_record_after, FramePath::kTypedRecord)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lakewatch
