#include "cli/average_command.h"

#include "cli/flags.h"
#include "rl/ddqn_learner.h"
#include "rl/policy_average.h"

namespace lakewatch {

int AverageCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  FlagSet flags("average",
                "Averages several networks weight by weight into one policy file (stochastic\n"
                "weight averaging): for snapshots of one training run, or a run and the network\n"
                "it was warm-started from; networks trained apart average to noise. All must\n"
                "have one architecture, observation channel and number of views of the grid\n"
                "trained through, read from the config.json beside each input: copy the run's\n"
                "config.json beside OUT.");
  flags.Add("out", "PATH", "where to write the averaged policy (atomically)");
  flags.AllowPositional("--out OUT.pt POLICY.pt POLICY.pt...");
  if (const std::optional<int> exit = flags.ParseOrExit(argc, argv, out, err)) return *exit;
  if (!flags.Has("out")) {
    err << "lakewatch: average: --out is required (where to write the averaged policy)\n";
    return 2;
  }
  ConfigureTorchForCpu();
  Result<AveragedPolicy> averaged = AveragePolicies(flags.Positional(), flags.Get("out"));
  if (!averaged.ok()) {
    err << "lakewatch: " << averaged.message() << "\n";
    return 2;
  }
  out << "averaged " << averaged.value().networks << " networks of " << averaged.value().parameters
      << " parameters (largest mean |weight - average| " << averaged.value().largest_mean_distance
      << ")\nwrote " << flags.Get("out") << "\n";
  return 0;
}

}  // namespace lakewatch
