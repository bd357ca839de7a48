#include "planners/planner_factory.h"

#include "planners/lawn_mower.h"
#include "planners/pso.h"
#include "planners/random_walker.h"

namespace lakewatch {

std::vector<std::string> PlannerNames() { return {"random", "lawnmower", "pso"}; }

Result<std::unique_ptr<Planner>> MakePlanner(const std::string& name,
                                             const EnvironmentConfig& config) {
  if (name == "random") return std::unique_ptr<Planner>(new RandomWalker(config.planners));
  if (name == "lawnmower") return std::unique_ptr<Planner>(new LawnMower());
  if (name == "pso") return std::unique_ptr<Planner>(new Pso(config.planners));
  std::string known;
  for (const std::string& n : PlannerNames()) known += (known.empty() ? "" : ", ") + n;
  return Status::InvalidArgument("planner \"" + name + "\": unknown (known: " + known + ")");
}

}  // namespace lakewatch
