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

// A generalized merge (§6.1 item 3) says so in both files; a plain one's files do not change.
TEST(ReportTest, AGeneralizedMergeIsNamedAndAPlainOneIsNot) {
  Report r = ReportNamed("s");
  EXPECT_FALSE(nlohmann::json::parse(ReportJson(r)).contains("generalize_grid"));
  EXPECT_EQ(ReportMarkdown(r).find("generalized"), std::string::npos);
  r.generalize_grid = 4.5;
  EXPECT_EQ(nlohmann::json::parse(ReportJson(r)).at("generalize_grid"), 4.5);
  EXPECT_NE(ReportMarkdown(r).find("goto-position points in the same 4.5 m cells count as "
                                   "duplicates"),
            std::string::npos);
}

// report.md and report.json count why roles failed, per phase and opponent count: each
// failed role of each trial once, under its reason; results from before reasons were kept
// count as "unknown".
TEST(ReportTest, CountsWhyRolesFailed) {
  Experiment e;
  e.plan.name = "Givengo";
  e.spec.add_opponent_counts(2);
  ExperimentRun run;
  auto agent = [](bool ok, FailureReason why) {
    AgentResult a;
    a.success = ok;
    a.failure = why;
    return a;
  };
  std::vector<TrialResult>& trials = run.results[Phase::PHASE_SEARCH][2];
  trials.resize(3);
  trials[0].agents = {agent(false, mural::v1::FAILURE_REASON_BALL_LOST),
                      agent(false, mural::v1::FAILURE_REASON_BALL_LOST)};
  trials[1].agents = {agent(false, mural::v1::FAILURE_REASON_POSTCONDITION_TIMEOUT),
                      agent(true, mural::v1::FAILURE_REASON_UNSPECIFIED)};
  trials[2].agents = {agent(false, mural::v1::FAILURE_REASON_UNSPECIFIED)};
  const Report r = BuildReport(e, run);
  const std::map<std::string, int> expected = {
      {"ball_lost", 2}, {"postcondition_timeout", 1}, {"unknown", 1}};
  EXPECT_EQ(r.failures.at("search").at(2), expected);
  EXPECT_TRUE(r.failures.at("train").at(2).empty());

  const std::string md = ReportMarkdown(r);
  EXPECT_NE(md.find("| phase | opp | role never bound | precondition timeout | no search solution "
                    "within the depth | postcondition timeout | ball lost to an opponent | trial "
                    "cycle limit | unknown |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| search | 2 | 0 | 0 | 0 | 1 | 2 | 0 | 1 |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| train | 2 | 0 | 0 | 0 | 0 | 0 | 0 | 0 |\n"), std::string::npos) << md;
  const nlohmann::json json = nlohmann::json::parse(ReportJson(r));
  EXPECT_EQ(json.at("failure_reasons").at("search").at("2").at("ball_lost"), 2);
  EXPECT_EQ(json.at("failure_reasons").at("search").at("2").at("unknown"), 1);
}

}  // namespace
}  // namespace mural::experiment
