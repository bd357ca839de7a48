#include "cli/field_sim_command.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "cli/environment_flags.h"
#include "cli/field_simulator.h"

namespace lakewatch {

int FieldSimCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("field-sim",
                "Drives a field mission on a running server over its HTTP API from a simulated\n"
                "lake: the vehicles start where the episode deploys them, post the lake's noisy\n"
                "readings, GET their next waypoints and go there, until the budget is spent.\n"
                "Lost connections are retried (a restarted server is ridden through).\n"
                "--compare also runs the same seed in simulation mode and exits 1 unless the\n"
                "trajectories are the same and the metrics agree.");
  AddEnvironmentFlags(flags);
  flags.Add("server", "URL", "the Lakewatch server", "http://127.0.0.1:8080");
  flags.Add("token-file", "FILE", "file holding the server's bearer token");
  flags.Add("planner", "NAME", "planner on the server: ddqn, random, lawnmower or pso", "ddqn");
  flags.Add("policy", "NAME", "ddqn: a bundled policy's name (default: the bundled one)");
  flags.Add("epsilon", "E", "ddqn: probability of a random fleet step", "0");
  flags.Add("episode", "K", "episode index: which lake (ground truth) and deployment", "0");
  flags.Add("mission", "ID",
            "continue this field mission (same seed, episode and config) instead of creating one");
  flags.Add("stop-at", "STEP", "stop when the mission reaches this step (continue with --mission)");
  flags.Add("retry-seconds", "S", "how long to wait for an unreachable server", "30");
  flags.AddSwitch("compare", "also run the same seed in simulation mode and compare");
  flags.Add("reading-hz", "HZ",
            "boats log readings at this rate while they travel (several a cell, and the cells "
            "on the way); default: one reading a step, where the boat arrives");
  flags.Add("speed", "M/S", "--reading-hz: the boats' speed", "1.5");
  flags.Add("write-lake", "FILE",
            "write the lake (ground truth, georeference) and the mission's spec to FILE and "
            "stop: what scripts/fake-rover's boats sample");
  flags.AddSwitch("quiet", "print only the summary");
  if (std::optional<int> done = flags.ParseOrExit(argc, argv, out, err)) return *done;
  auto fail = [&](const std::string& message) {
    err << "lakewatch: " << message << "\n";
    return 2;
  };
  Result<ResolvedEnvironment> env = EnvironmentFromFlags(flags, false);
  if (!env.ok()) return fail(env.message());
  FieldSimOptions o;
  o.server = flags.Get("server");
  o.config = env.value().config;
  o.map = env.value().map;
  o.builtin_map = !flags.Has("map-file");
  o.planner = flags.Get("planner");
  o.policy = flags.Get("policy");
  o.mission = flags.Get("mission");
  o.compare = flags.Switch("compare");
  o.write_lake = flags.Get("write-lake");
  if (!o.write_lake.empty() && (o.compare || !o.mission.empty()))
    return fail("--write-lake: not with --compare or --mission (it writes a new mission's lake)");
  Result<double> epsilon = flags.GetDouble("epsilon", 0.0, 1.0);
  if (!epsilon.ok()) return fail(epsilon.message());
  o.epsilon = epsilon.value();
  Result<int64_t> episode = flags.GetInt("episode", 0, INT64_MAX);
  if (!episode.ok()) return fail(episode.message());
  o.episode = static_cast<uint64_t>(episode.value());
  if (flags.Has("stop-at")) {
    Result<int64_t> stop = flags.GetInt("stop-at", 1, 100000);
    if (!stop.ok()) return fail(stop.message());
    o.stop_at_step = static_cast<int>(stop.value());
  }
  if (flags.Has("reading-hz")) {
    Result<double> hz = flags.GetDouble("reading-hz", 0.001, 100.0);
    if (!hz.ok()) return fail(hz.message());
    Result<double> speed = flags.GetDouble("speed", 0.01, 100.0);
    if (!speed.ok()) return fail(speed.message());
    o.reading_hz = hz.value();
    o.speed_m_s = speed.value();
    // The server's steps are then the cells the readings fell in, not the lake's moves.
    if (o.compare || !o.mission.empty() || o.stop_at_step > 0)
      return fail(
          "--reading-hz: not with --compare, --mission or --stop-at (the server's steps "
          "are the cells the readings fall in, not the lake's steps)");
    if (!o.map.geo()) return fail("--reading-hz: the map has no georeference (no cell size)");
  } else if (flags.Has("speed")) {
    return fail("--speed: only with --reading-hz");
  }
  Result<double> retry = flags.GetDouble("retry-seconds", 0.0, 3600.0);
  if (!retry.ok()) return fail(retry.message());
  o.retry_seconds = retry.value();
  if (flags.Has("token-file")) {
    std::ifstream in(flags.Get("token-file"));
    if (!in) return fail("--token-file: cannot read " + flags.Get("token-file"));
    std::getline(in, o.token);
  }
  const bool quiet = flags.Switch("quiet");
  Result<FieldSimReport> r = RunFieldSim(o, [&](const std::string& line) {
    if (!quiet) out << line << "\n";
  });
  if (!r.ok()) {
    err << "lakewatch: field-sim: " << r.message() << "\n";
    return 1;
  }
  const FieldSimReport& rep = r.value();
  if (rep.lake_written) {
    out << "lake and mission spec written to " << o.write_lake << "\n";
    return 0;
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "field mission %s: %d steps, %d readings sent, %d retries; server map vs the "
                "lake: RMSE %.6f, wRMSE peaks %.6f, R2 %.6f\n",
                rep.mission.c_str(), rep.steps, rep.readings_sent, rep.retries, rep.metrics.rmse,
                rep.metrics.wrmse_peaks, rep.metrics.r2);
  out << line;
  if (!rep.next_ms.empty()) {
    std::vector<double> ms = rep.next_ms;
    std::sort(ms.begin(), ms.end());
    auto at = [&ms](double q) {
      return ms[std::min(ms.size() - 1, static_cast<size_t>(q * ms.size()))];
    };
    std::snprintf(line, sizeof line,
                  "GET next: %zu asks, median %.1f ms, p95 %.1f ms, max %.1f ms\n", ms.size(),
                  at(0.5), at(0.95), ms.back());
    out << line;
  }
  if (!rep.finished) {
    out << "stopped at step " << rep.steps << ": continue with --mission " << rep.mission << "\n";
    return 0;
  }
  if (!rep.compared) return 0;
  std::snprintf(line, sizeof line,
                "simulation mode, same seed: RMSE %.6f, wRMSE peaks %.6f, R2 %.6f; largest "
                "metric difference %.2g\n",
                rep.simulation_metrics.rmse, rep.simulation_metrics.wrmse_peaks,
                rep.simulation_metrics.r2, rep.max_metric_difference);
  out << line;
  if (!rep.same_trajectory) {
    out << "DIFFERENT trajectories: " << rep.first_difference << "\n";
    return 1;
  }
  if (rep.max_metric_difference > 1e-6) {
    out << "DIFFERENT metrics\n";
    return 1;
  }
  out << "same trajectory and metrics as simulation mode\n";
  return 0;
}

}  // namespace lakewatch
