#include "core/json_reader.h"

#include <gtest/gtest.h>

namespace lakewatch {
namespace {

using nlohmann::json;

enum class Colour { kRed, kGreen };
constexpr std::array<EnumName<Colour>, 2> kColourNames = {
    {{Colour::kRed, "red"}, {Colour::kGreen, "green"}}};

TEST(JsonReader, ReadsClaimedKeysAndNamesTheFirstUnknownOneByPath) {
  const json j = json::parse(
      R"({"n": 3, "x": 0.5, "ok": true, "name": "a", "tags": ["p", "q"], "at": [2, 5],
          "colour": "green", "$comment": "ignored", "extra": 1})");
  JsonReader r(j, "outer");
  int n = 0;
  double x = 0;
  bool ok = false;
  std::string name;
  std::vector<std::string> tags;
  Cell at;
  Colour colour = Colour::kRed;
  ASSERT_TRUE(r.Integer("n", n, 0, 10).ok());
  ASSERT_TRUE(r.Number("x", x, 0.0, 1.0).ok());
  ASSERT_TRUE(r.Bool("ok", ok).ok());
  ASSERT_TRUE(r.String("name", name).ok());
  ASSERT_TRUE(r.Strings("tags", tags).ok());
  ASSERT_TRUE(r.CellAt("at", at).ok());
  ASSERT_TRUE(r.Enum("colour", colour, kColourNames).ok());
  EXPECT_EQ(n, 3);
  EXPECT_EQ(x, 0.5);
  EXPECT_TRUE(ok);
  EXPECT_EQ(name, "a");
  EXPECT_EQ(tags, (std::vector<std::string>{"p", "q"}));
  EXPECT_EQ(at, (Cell{2, 5}));
  EXPECT_EQ(colour, Colour::kGreen);
  EXPECT_EQ(r.RejectUnknown().message(), "outer.extra: unknown key");
  int absent = 7;
  EXPECT_TRUE(r.Integer("missing", absent, 0, 1).ok());
  EXPECT_EQ(absent, 7) << "an absent key leaves the default";
}

TEST(JsonReader, RefusesWrongTypesAndValuesOutsideTheirRangeBeforeNarrowing) {
  const json j = json::parse(
      R"({"big": 4294967299, "neg": -1, "half": 2.5, "inf": 1e308, "s": 3, "c": "blue",
          "cell": [4294967299, 1]})");
  JsonReader r(j, "");
  int v = 0;
  EXPECT_EQ(r.Integer("big", v, 0, 100).message(), "big: 4294967299 is outside [0, 100]");
  EXPECT_EQ(v, 0);
  uint32_t u = 0;
  EXPECT_EQ(r.Integer("neg", u, 0, 10).message(), "neg: -1 is outside [0, 10]");
  EXPECT_EQ(r.Integer("half", v, 0, 10).message(), "half: expected an integer");
  double d = 0;
  EXPECT_EQ(r.Number("inf", d, 0.0, 1e6).message(), "inf: 1e+308 is outside [0, 1e+06]");
  std::string s;
  EXPECT_EQ(r.String("s", s).message(), "s: expected a string");
  Colour c = Colour::kRed;
  EXPECT_EQ(r.Enum("c", c, kColourNames).message(), "c: \"blue\" is not one of red, green");
  Cell cell;
  EXPECT_EQ(r.CellAt("cell", cell).message(), "cell: expected a cell [row, col] of two integers");
  EXPECT_EQ(JsonReader(json::array(), "spec").ExpectObject().message(), "spec: expected an object");
}

TEST(EnumNames, ReadAndWrittenThroughOneTable) {
  EXPECT_STREQ(NameOf(Colour::kGreen, kColourNames), "green");
  EXPECT_EQ(ValueOf("red", kColourNames), Colour::kRed);
  EXPECT_FALSE(ValueOf("Red", kColourNames).has_value());
  EXPECT_EQ(Choices(kColourNames), "red, green");
}

}  // namespace
}  // namespace lakewatch
