#include "analysis/json_text.h"

#include <gtest/gtest.h>

namespace plavis::analysis {
namespace {

using core::Json;

TEST(JsonText, ScalarArraysOnOneLineOthersIndented) {
  const Json j = Json::parse(R"({"a": [1, 2.5, "x", null, true], "b": {"c": [[1, 2], [3]]},
                                 "e": [], "f": {}, "g": [{"h": -24.0}]})");
  EXPECT_EQ(JsonText(j),
            "{\n  \"a\": [1, 2.5, \"x\", null, true],\n  \"b\": {\n    \"c\": [\n      [1, 2],\n"
            "      [3]\n    ]\n  },\n  \"e\": [],\n  \"f\": {},\n  \"g\": [\n    {\n"
            "      \"h\": -24\n    }\n  ]\n}");
}

TEST(JsonText, NumbersReadBackExactlyAndStringsAreEscaped) {
  Json j = Json::object();
  j["x"] = {0.1, 1.0 / 3, 1e-80, -0.0, 123456789012345678.0, 2.5e300};
  j["i"] = {-9007199254740993LL, 18446744073709551615ULL};
  j["nan"] = std::nan("");
  j["s"] = "a\"b\\c\n\t\x01 é";
  const Json back = Json::parse(JsonText(j));
  for (std::size_t k = 0; k < j["x"].size(); ++k) {
    EXPECT_EQ(back["x"][k].get<double>(), j["x"][k].get<double>()) << k;
  }
  EXPECT_EQ(back["i"], j["i"]);
  EXPECT_TRUE(back["nan"].is_null());
  EXPECT_EQ(back["s"], j["s"]);
  EXPECT_NE(JsonText(j).find(R"("a\"b\\c\n\t\u0001 é")"), std::string::npos);
  // A byte that is not UTF-8 (a Latin-1 é) becomes U+FFFD instead of invalid JSON.
  EXPECT_EQ(JsonText(Json("caf\xE9")), "\"caf\xEF\xBF\xBD\"");
}

}  // namespace
}  // namespace plavis::analysis
