// The field link's reading-to-route latency (docs/field-link.md; issue target: at most 1 s
// at the 95th percentile): a boat's reading in, the new route verified on the boat by
// read-back. Four fake ArduPilot boats (scripts/fake-rover, node) on loopback, linked by a
// real server in this process with the settings of the end-to-end test (replan_s 0.5,
// timeout_s 0.2, horizon 6). Each iteration is one 20 s session from a fresh server: its
// reported time is the session's 95th percentile (manual time); counters give the median
// and the samples. Baseline in the same run: the same session with no packet lost, beside
// 10 % lost each way.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "http/api_server.h"

// Last: <httplib.h> pulls in <resolv.h> (see server/http/api_server.cc).
#include <httplib.h>

namespace lakewatch {
namespace {

using nlohmann::json;

// A child process (the fake boats), killed when this goes.
struct Child {
  pid_t pid = -1;
  explicit Child(std::vector<std::string> args) {
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid = fork();
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      dup2(null, 2);
      execvp(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid <= 0) return;
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
};

void BM_FieldLinkReadingToVerifiedRoute(benchmark::State& state, double loss) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("lakewatch_bench_link_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string lake = (dir / "lake.json").string();
  const std::string rover =
      std::string(LAKEWATCH_SOURCE_DIR) + "/scripts/fake-rover/fake-rover.mjs";
  {
    std::ofstream(dir / "config.json") << R"({"fleet": {"budget": 200}})";
    const std::string write =
        std::string(LAKEWATCH_BINARY_DIR) + "/lakewatch field-sim --seed 3 --config " +
        (dir / "config.json").string() + " --write-lake " + lake + " > /dev/null";
    if (std::system(write.c_str()) != 0 ||
        !std::filesystem::exists(std::string(LAKEWATCH_SOURCE_DIR) +
                                 "/scripts/fake-rover/node_modules/node-mavlink")) {
      state.SkipWithError(
          "needs build/lakewatch and scripts/fake-rover's node_modules (make setup)");
      return;
    }
  }
  json doc;
  std::ifstream(lake) >> doc;
  int session = 0;
  double p50_sum = 0, samples_sum = 0;
  for (auto _ : state) {
    ServerOptions options;
    options.port = 0;
    options.ws_port = 0;
    options.data_dir = (dir / ("data" + std::to_string(session))).string();
    std::unique_ptr<ApiServer> server = ApiServer::Start(options).take();
    httplib::Client http("127.0.0.1", server->port());
    const int port = 21000 + (getpid() % 1000) * 8 + (session++ % 2) * 4;
    Child boats({"node", rover, "--lake", lake, "--port", std::to_string(port), "--speed", "60",
                 "--reading-hz", "4", "--loss", std::to_string(loss), "--seed",
                 std::to_string(session)});
    std::this_thread::sleep_for(std::chrono::milliseconds(800));  // node starting
    auto created = http.Post("/api/v1/missions", doc["mission"].dump(), "application/json");
    if (!created || created->status != 201) {
      state.SkipWithError("the mission was not created");
      break;
    }
    const std::string base =
        "/api/v1/missions/" + json::parse(created->body)["id"].get<std::string>();
    json vehicles = json::array();
    for (size_t i = 0; i < doc["mission"]["vehicles"].size(); ++i)
      vehicles.push_back(
          {{"name", doc["mission"]["vehicles"][i]["name"]},
           {"endpoint", "udp:127.0.0.1:" + std::to_string(port + static_cast<int>(i))}});
    const json settings = {
        {"vehicles", vehicles}, {"horizon", 6}, {"replan_s", 0.5}, {"timeout_s", 0.2}};
    auto linked = http.Post(base + "/link", settings.dump(), "application/json");
    if (!linked || linked->status != 201) {
      state.SkipWithError("the link did not start");
      break;
    }
    std::this_thread::sleep_for(std::chrono::seconds(20));
    const json view = json::parse(http.Get(base + "/link")->body);
    const json& latency = view["latency_ms"];
    if (latency["samples"].get<int>() < 5) {
      state.SkipWithError("fewer than 5 routes verified in 20 s");
      break;
    }
    state.SetIterationTime(latency["p95"].get<double>() / 1000.0);
    p50_sum += latency["p50"].get<double>();
    samples_sum += latency["samples"].get<int>();
    http.Delete(base + "/link");
    server.reset();
  }
  state.counters["p50_ms"] = p50_sum / std::max(1, session);
  state.counters["routes_verified"] = samples_sum / std::max(1, session);
  std::filesystem::remove_all(dir);
}
BENCHMARK_CAPTURE(BM_FieldLinkReadingToVerifiedRoute, no_loss, 0.0)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_FieldLinkReadingToVerifiedRoute, loss_10pct, 0.1)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);

}  // namespace
}  // namespace lakewatch
