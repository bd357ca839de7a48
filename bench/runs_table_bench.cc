// The runs table's first page as the dashboard asks for it, through the real server, with
// 10 000 missions in its database against 50 (the baseline, same run): newest first (the
// page's default), sorted by final RMSE, and a text search. Target: at most 50 ms with
// 10 000 missions.
//
// The database is filled once per size: one real mission run to its end through the API,
// then its rows copied under new ids in SQL (each copy a whole mission: spec, labels, every
// step), so that every row is one the server wrote.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "http/api_server.h"
#include "store/database.h"

// Last: <httplib.h> pulls in <resolv.h> (see server/http/api_server.cc).
#include <httplib.h>

namespace lakewatch {
namespace {

using nlohmann::json;

std::string DataDirFor(int missions) {
  return (std::filesystem::temp_directory_path() /
          ("lakewatch_bench_runs_" + std::to_string(missions)))
      .string();
}

// A data folder holding `missions` missions (made once, kept for the next benchmark).
std::string FilledDataDir(int missions) {
  const std::string dir = DataDirFor(missions);
  if (std::filesystem::exists(dir + "/ready")) return dir;
  std::filesystem::remove_all(dir);
  {
    ServerOptions options;
    options.port = options.ws_port = 0;
    options.data_dir = dir;
    std::unique_ptr<ApiServer> server = ApiServer::Start(options).take();
    httplib::Client http("127.0.0.1", server->port());
    auto made =
        http.Post("/api/v1/missions",
                  R"({"planner": "random", "seed": 3, "name": "survey 0", "tags": ["bench"]})",
                  "application/json");
    const std::string id = json::parse(made->body)["id"];
    http.Post("/api/v1/missions/" + id + "/run", R"({"step_delay_ms": 0})", "application/json");
    while (json::parse(http.Get("/api/v1/missions/" + id)->body)["state"] != "FINISHED")
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::unique_ptr<Database> db = Database::Open(dir + "/lakewatch.db").take();
  // Copies 1..n-1 of mission 0: ids m-<16 hex digits of k>, names "survey k", RMSEs spread.
  const std::string copies =
      "WITH RECURSIVE k(n) AS (SELECT 1 UNION ALL SELECT n + 1 FROM k WHERE n < ?1) ";
  const Status filled = db->Transaction([&](Database& d) -> Status {
    for (const std::string& sql :
         {copies +
              "INSERT INTO missions(id, created, spec, state, steps, name, tags, notes, archived,"
              " mode, planner, map, policy, rmse, peak, first_step, last_step)"
              " SELECT printf('m-%016x', n), created + n, spec, state, steps, 'survey ' || n, tags,"
              " notes, 0, mode, planner, map, policy, rmse * (1 + (n % 97) / 100.0), peak,"
              " first_step + n, last_step + n FROM missions, k",
          copies + "INSERT INTO mission_steps(mission_id, t, record)"
                   " SELECT printf('m-%016x', n), t, record FROM mission_steps, k"}) {
      Result<int64_t> r = d.Execute(sql, {int64_t{missions - 1}});
      if (!r.ok()) return r.status();
    }
    return Status::Ok();
  });
  if (!filled.ok()) return "";
  std::ofstream(dir + "/ready") << missions << "\n";
  return dir;
}

enum class Ask { kNewest, kSortedByRmse, kSearched };

void BM_MissionsFirstPage(benchmark::State& state, Ask ask) {
  const int missions = static_cast<int>(state.range(0));
  const std::string dir = FilledDataDir(missions);
  if (dir.empty()) {
    state.SkipWithError("could not fill the database");
    return;
  }
  ServerOptions options;
  options.port = options.ws_port = 0;
  options.data_dir = dir;
  std::unique_ptr<ApiServer> server = ApiServer::Start(options).take();
  httplib::Client http("127.0.0.1", server->port());
  const char* path = ask == Ask::kNewest         ? "/api/v1/missions?order=newest&limit=10"
                     : ask == Ask::kSortedByRmse ? "/api/v1/missions?sort=rmse&dir=desc&limit=10"
                                                 : "/api/v1/missions?q=survey%2042&limit=10";
  for (auto _ : state) {
    auto page = http.Get(path);
    if (!page || page->status != 200) {
      state.SkipWithError("the list did not answer 200");
      return;
    }
    benchmark::DoNotOptimize(page->body.data());
  }
  state.counters["missions"] = missions;
}

BENCHMARK_CAPTURE(BM_MissionsFirstPage, newest, Ask::kNewest)
    ->Arg(50)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MissionsFirstPage, sorted_by_rmse, Ask::kSortedByRmse)
    ->Arg(50)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_MissionsFirstPage, searched, Ask::kSearched)
    ->Arg(50)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace lakewatch
