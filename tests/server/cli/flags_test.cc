#include "cli/flags.h"

#include <gtest/gtest.h>

#include <optional>
#include <sstream>

namespace lakewatch {
namespace {

FlagSet Make() {
  FlagSet f("test", "A test command.");
  f.Add("seed", "N", "seed", "3");
  f.Add("sds", "LIST", "sds");
  f.AddSwitch("quiet", "quiet");
  return f;
}

Status Parse(FlagSet& f, std::vector<const char*> args) {
  args.insert(args.begin(), {"lakewatch", "test"});
  return f.Parse(static_cast<int>(args.size()), args.data(), 2);
}

TEST(Flags, ParsesBothFormsAndSwitches) {
  FlagSet f = Make();
  ASSERT_TRUE(Parse(f, {"--seed", "7", "--sds=0.1,0.2", "--quiet"}).ok());
  EXPECT_EQ(f.GetInt("seed", 0, 100).value(), 7);
  EXPECT_EQ(f.GetDoubleList("sds", 0, 1).value(), (std::vector<double>{0.1, 0.2}));
  EXPECT_TRUE(f.Switch("quiet"));
  FlagSet g = Make();
  ASSERT_TRUE(Parse(g, {}).ok());
  EXPECT_EQ(g.GetInt("seed", 0, 100).value(), 3);  // default
  EXPECT_FALSE(g.Has("seed"));
}

TEST(Flags, ErrorsNameTheFlag) {
  struct Case {
    std::vector<const char*> args;
    const char* message;
  };
  const Case cases[] = {
      {{"--sead", "1"}, "test: unknown flag --sead (see --help)"},
      {{"--seed"}, "test: --seed needs a value"},
      {{"--quiet=yes"}, "test: --quiet takes no value"},
      {{"stray"}, "test: unexpected argument \"stray\" (see --help)"},
      {{"--seed", "1", "--seed", "2"}, "test: --seed given twice"},
  };
  for (const Case& c : cases) {
    FlagSet f = Make();
    Status st = Parse(f, c.args);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.message(), c.message);
  }
  FlagSet f = Make();
  ASSERT_TRUE(Parse(f, {"--seed", "x1", "--sds", "0.1,,0.3"}).ok());
  EXPECT_EQ(f.GetInt("seed", 0, 10).message(), "test: --seed: \"x1\" is not an integer");
  EXPECT_EQ(f.GetDoubleList("sds", 0, 1).message(), "test: --sds: \"\" is not a number");
  FlagSet h = Make();
  ASSERT_TRUE(Parse(h, {"--seed", "11", "--sds", "0.1,2"}).ok());
  EXPECT_EQ(h.GetInt("seed", 0, 10).message(), "test: --seed: 11 is outside [0, 10]");
  EXPECT_EQ(h.GetDoubleList("sds", 0, 1).message(), "test: --sds: 2 is outside [0, 1]");
}

TEST(Flags, HelpListsEveryFlag) {
  FlagSet f = Make();
  ASSERT_TRUE(Parse(f, {"--help"}).ok());
  EXPECT_TRUE(f.help_requested());
  const std::string usage = f.Usage();
  EXPECT_NE(usage.find("--seed N"), std::string::npos);
  EXPECT_NE(usage.find("(default: 3)"), std::string::npos);
  EXPECT_NE(usage.find("--quiet"), std::string::npos);
}

TEST(FlagSet, ParseOrExitAnswersHelpAndBadFlags) {
  auto run = [](std::vector<const char*> args, std::string& out, std::string& err) {
    FlagSet flags("demo", "A demo.");
    flags.Add("n", "N", "a number");
    std::ostringstream o, e;
    const std::optional<int> exit =
        flags.ParseOrExit(static_cast<int>(args.size()), args.data(), o, e);
    out = o.str();
    err = e.str();
    return exit;
  };
  std::string out, err;
  EXPECT_EQ(run({"lakewatch", "demo", "--n", "3"}, out, err), std::nullopt);
  EXPECT_EQ(run({"lakewatch", "demo", "--help"}, out, err), 0);
  EXPECT_NE(out.find("usage: lakewatch demo [flags]\n"), std::string::npos);
  EXPECT_EQ(run({"lakewatch", "demo", "--m"}, out, err), 2);
  EXPECT_EQ(err, "lakewatch: demo: unknown flag --m (see --help)\n");
}

TEST(FlagSet, ACommandWithArgumentsShowsThemInItsOneUsageLine) {
  FlagSet flags("merge", "Merges parts.");
  flags.Add("json", "PATH", "where to write");
  flags.AllowPositional("PART... [--json OUT]");
  const std::string usage = flags.Usage();
  EXPECT_EQ(usage.rfind("usage: lakewatch merge PART... [--json OUT]\n\nMerges parts.\n", 0), 0u)
      << usage;
  EXPECT_EQ(usage.find("usage:", 1), std::string::npos) << usage;
  ASSERT_TRUE(Parse(flags, {"a.json", "--json", "out.json", "b.json"}).ok());
  EXPECT_EQ(flags.Positional(), (std::vector<std::string>{"a.json", "b.json"}));
}

}  // namespace
}  // namespace lakewatch
