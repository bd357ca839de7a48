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

#include "core/map_library.h"
#include "core/scenario.h"
#include "http/api_server.h"
#include "planners/mission.h"
#include "planners/planner_factory.h"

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
    const EpisodeRecord r = RunMission(episode, *planner, {}, /*with_maps=*/true);
    steps += static_cast<int64_t>(r.steps.size()) - 1;
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MissionSteppedInProcess)->Unit(benchmark::kMillisecond)->UseRealTime();

// GET .../frames/40/mean.png of a finished mission over loopback: rendered on every request
// (--frame-cache-mb 0, the baseline), a cache hit, and If-None-Match answered 304.
enum class FrameRequest { kRendered, kCacheHit, kNotModified };
void BM_FrameRequest(benchmark::State& state, FrameRequest kind) {
  ServerOptions options;
  options.port = 0;
  options.ws_port = 0;
  options.frame_cache_bytes = kind == FrameRequest::kRendered ? 0 : size_t{64} << 20;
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
  const auto first = http.Get(path.c_str());
  const httplib::Headers conditional = {{"If-None-Match", first->get_header_value("ETag")}};
  for (auto _ : state) {
    const auto r = kind == FrameRequest::kNotModified ? http.Get(path.c_str(), conditional)
                                                      : http.Get(path.c_str());
    if (!r || r->status != (kind == FrameRequest::kNotModified ? 304 : 200))
      state.SkipWithError("unexpected answer");
    benchmark::DoNotOptimize(r->body.size());
  }
  server->Stop();
  std::filesystem::remove_all(options.data_dir);
}
BENCHMARK_CAPTURE(BM_FrameRequest, rendered_every_time, FrameRequest::kRendered)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FrameRequest, cache_hit, FrameRequest::kCacheHit)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_FrameRequest, not_modified_304, FrameRequest::kNotModified)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace lakewatch
