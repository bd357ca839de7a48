#include "cli/average_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/map_library.h"
#include "rl/ddqn_learner.h"
#include "rl/policy_library.h"
#include "server/cli/command_run.h"

namespace lakewatch {
namespace {

using testing::CommandRun;

CommandRun Average(std::vector<const char*> args) {
  return testing::Call(AverageCommand, "average", std::move(args));
}

TEST(AverageCommand, TheBundledPolicyWithItselfIsItselfAndBadInputIsRefusedInWords) {
  const std::string bundled = BundledPolicyPath().value();
  const std::string out =
      (std::filesystem::temp_directory_path() / ("lw-avg-" + std::to_string(::getpid()) + ".pt"))
          .string();
  const CommandRun r = Average({"--out", out.c_str(), bundled.c_str(), bundled.c_str()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("averaged 2 networks of"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(largest mean |weight - average| 0)"), std::string::npos) << r.out;
  const GridMap map = LoadBuiltinMap("acoruna").take();
  EXPECT_EQ(DdqnLearner::FromPolicyFile(out, map).take()->FlatParameters(),
            DdqnLearner::FromPolicyFile(bundled, map).take()->FlatParameters());
  std::filesystem::remove(out);

  const CommandRun no_out = Average({bundled.c_str(), bundled.c_str()});
  EXPECT_EQ(no_out.code, 2);
  EXPECT_NE(no_out.err.find("--out is required"), std::string::npos) << no_out.err;
  const CommandRun one = Average({"--out", out.c_str(), bundled.c_str()});
  EXPECT_EQ(one.code, 2);
  EXPECT_NE(one.err.find("at least two policy files"), std::string::npos) << one.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  const CommandRun help = Average({"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("usage: lakewatch average --out OUT.pt"), std::string::npos);
}

}  // namespace
}  // namespace lakewatch
