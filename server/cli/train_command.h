// `lakewatch train`: Double DQN training, resumable from its last checkpoint.
#pragma once

#include <ostream>

namespace lakewatch {

int TrainCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
