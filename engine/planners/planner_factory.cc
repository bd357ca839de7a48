#include "planners/planner_factory.h"

#include "planners/random_walker.h"

namespace lakewatch {

std::vector<std::string> PlannerNames() { return {"random"}; }

Result<std::unique_ptr<Planner>> MakePlanner(const std::string& name,
                                             const EnvironmentConfig& /*config*/) {
  if (name == "random") return std::unique_ptr<Planner>(new RandomWalker());
  std::string known;
  for (const std::string& n : PlannerNames()) known += (known.empty() ? "" : ", ") + n;
  return Status::Error("planner \"" + name + "\": unknown (known: " + known + ")");
}

}  // namespace lakewatch
