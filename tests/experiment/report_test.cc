// report.json is JSON whatever a spec is called: a strict parser (nlohmann's) reads every
// field back. Its strings once went out with only quotes and backslashes escaped, so a spec
// name with a newline made the file invalid.
#include "experiment/report.h"

#include <limits>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace mural::experiment {
namespace {

Report ReportNamed(const std::string& spec) {
  Report r;
  r.plan = "Singlepass";
  r.spec = spec;
  r.opponents = {1, 2};
  r.trials["train"] = 10;
  r.success_rate["retrieval"][1] = 0.5;
  r.success_rate["rl"][2] = 0.125;
  r.rl_last100_mean = {{1, 0.25}, {2, 0.75}};
  r.rl_last100_std = {{1, 0.01}, {2, 0.02}};
  r.cases.push_back({10, 1, "A\x7f\"", 3});
  r.t_tests.push_back({"RL vs Search", "all", {2, 1, std::numeric_limits<double>::infinity(), 0}});
  return r;
}

TEST(ReportJsonTest, ASpecNameWithControlCharactersStillMakesValidJson) {
  const Report r = ReportNamed("two\nlines\tand \"quotes\" \\ \x01\x1f end\r");
  const std::string json = ReportJson(r);
  ASSERT_TRUE(nlohmann::json::accept(json)) << json;
  const nlohmann::json parsed = nlohmann::json::parse(json);
  EXPECT_EQ(parsed.at("spec"), r.spec);
  EXPECT_EQ(parsed.at("plan"), "Singlepass");
  EXPECT_EQ(parsed.at("trials").at("train"), 10);
  EXPECT_EQ(parsed.at("success_rate").at("retrieval").at("1"), 0.5);
  EXPECT_EQ(parsed.at("success_rate").at("rl").at("2"), 0.125);
  EXPECT_TRUE(parsed.at("success_rate").at("search").empty());
  EXPECT_EQ(parsed.at("rl_last100").at("2").at("mean"), 0.75);
  EXPECT_EQ(parsed.at("cases").at(0).at("role"), "A\x7f\"");
  EXPECT_TRUE(parsed.at("t_tests").at(0).at("t").is_null());  // infinity: no JSON number
  EXPECT_FALSE(parsed.contains("dissertation_success_rate"));
  // The escapes report.json has always used, so the bytes stay the same.
  EXPECT_NE(json.find(R"("two\nlines\u0009and \"quotes\" \\ \u0001\u001f end\u000d")"),
            std::string::npos)
      << json;
}

}  // namespace
}  // namespace mural::experiment
