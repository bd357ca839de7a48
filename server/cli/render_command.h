// `lakewatch render`: one layer of a recorded episode as a PNG.
#pragma once

#include <ostream>

namespace lakewatch {

int RenderCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
