#include "core/json_file.h"

#include <gtest/gtest.h>

namespace lakewatch {
namespace {

TEST(JsonFile, NestingDepthByHand) {
  EXPECT_EQ(JsonNestingDepth("12"), 0);
  EXPECT_EQ(JsonNestingDepth("[]"), 1);
  EXPECT_EQ(JsonNestingDepth(R"({"a": [1, {"b": []}], "c": {}})"), 4);
  // Brackets inside strings, escaped quotes included, are text.
  EXPECT_EQ(JsonNestingDepth(R"({"a": "[[[{{{", "b": "\"[[[\\"})"), 1);
  // The scan stops once past the limit.
  EXPECT_EQ(JsonNestingDepth(std::string(1000, '['), 10), 11);
}

TEST(JsonFile, ParseRefusesDeepNestingBeforeParsing) {
  const std::string ok = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_TRUE(ParseJson(ok, "body").ok());
  const std::string deep = "{\"a\":" + std::string(120000, '[') + std::string(120000, ']') + "}";
  Result<nlohmann::json> r = ParseJson(deep, "body");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "body: JSON nested deeper than 64 levels");
  EXPECT_EQ(ParseJson("{\"a\":}", "x.json").message().rfind("x.json: invalid JSON: ", 0), 0u);
}

}  // namespace
}  // namespace lakewatch
