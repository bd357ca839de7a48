// Writing a file so that readers see either the old file or the whole new one,
// never half of it: write a temporary file beside it, flush, then rename.
#pragma once

#include <string>

#include "core/status.h"

namespace lakewatch {

Status WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace lakewatch
