// lakewatch jobs task DIR: one task of a cluster job (cluster_task.h), as Slurm or a
// Kubernetes pod runs it. lakewatch jobs manifest ID: an evaluate job as a Kubernetes
// Indexed Job (a ConfigMap with its task and the Job), printed as YAML.
#pragma once

#include <ostream>

namespace lakewatch {

int JobsCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace lakewatch
