// lakewatch: one binary, one subcommand per job.
#include <cstring>
#include <iostream>
#include <optional>
#include <string>

#include "cli/average_command.h"
#include "cli/evaluate_command.h"
#include "cli/field_sim_command.h"
#include "cli/figures_command.h"
#include "cli/jobs_command.h"
#include "cli/merge_command.h"
#include "cli/mission_command.h"
#include "cli/render_command.h"
#include "cli/serve_command.h"
#include "cli/train_command.h"
#include "core/keep_freed_memory.h"

namespace {
constexpr const char* kUsage =
    "usage: lakewatch <command> [flags]\n"
    "\n"
    "Plans and inspects the paths of fleets of autonomous surface vehicles that map\n"
    "water contamination (Gaussian Process surrogate, heuristic and learned planners).\n"
    "\n"
    "commands:\n"
    "  mission   run one episode and print its per-step metrics\n"
    "  evaluate  compare planners over many episodes (the paper's Table 4)\n"
    "  merge     merge a sharded evaluation's partial results\n"
    "  train     train the Double DQN (resumable)\n"
    "  average   average snapshots of one training run into one policy (SWA)\n"
    "  render    draw a layer of a recorded episode as a PNG\n"
    "  figures   draw an evaluation's charts (metric curves, box plots) as PNGs\n"
    "  serve     run the dashboard server (REST + WebSocket API, web frontend)\n"
    "  field-sim drive a field mission on a server from a simulated lake (no boats)\n"
    "  jobs      run one task of a cluster job; print a job as a Kubernetes manifest\n"
    "  version   print the version\n"
    "  help      show this help\n"
    "\n"
    "Run 'lakewatch <command> --help' for a command's flags.\n";
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "help") || !std::strcmp(argv[1], "--help") ||
      !std::strcmp(argv[1], "-h")) {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  // A batch command keeps what it frees for reuse (core/keep_freed_memory.h); the server,
  // long-lived and many-threaded, gives it back.
  std::optional<lakewatch::KeepFreedMemory> keep_freed_memory;
  if (command != "serve") keep_freed_memory.emplace();
  if (command == "mission") return lakewatch::MissionCommand(argc, argv, std::cout, std::cerr);
  if (command == "evaluate") return lakewatch::EvaluateCommand(argc, argv, std::cout, std::cerr);
  if (command == "train") return lakewatch::TrainCommand(argc, argv, std::cout, std::cerr);
  if (command == "average") return lakewatch::AverageCommand(argc, argv, std::cout, std::cerr);
  if (command == "render") return lakewatch::RenderCommand(argc, argv, std::cout, std::cerr);
  if (command == "merge") return lakewatch::MergeCommand(argc, argv, std::cout, std::cerr);
  if (command == "serve") return lakewatch::ServeCommand(argc, argv, std::cout, std::cerr);
  if (command == "field-sim") return lakewatch::FieldSimCommand(argc, argv, std::cout, std::cerr);
  if (command == "jobs") return lakewatch::JobsCommand(argc, argv, std::cout, std::cerr);
  if (command == "figures") return lakewatch::FiguresCommand(argc, argv, std::cout, std::cerr);
  if (command == "version" || command == "--version") {
    std::cout << "lakewatch " << LAKEWATCH_VERSION << "\n";
    return 0;
  }
  std::cerr << "lakewatch: unknown command \"" << command << "\" (see lakewatch help)\n";
  return 2;
}
