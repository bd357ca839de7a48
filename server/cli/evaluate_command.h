// `lakewatch evaluate`: planners x fleets x episodes, as the paper's Table 4.
#pragma once

#include <ostream>
#include <string>
#include <utility>

#include "core/status.h"

namespace lakewatch {

// --shard: "I/N"; "slurm" (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_COUNT);
// "indexed/N" (JOB_COMPLETION_INDEX, N). Returns (index, count), 0 <= index < count.
Result<std::pair<int, int>> ParseShard(const std::string& text);

int EvaluateCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
