// report.json is JSON whatever a spec is called: its strings go through base/json_string.h.
#include "experiment/report.h"

#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"

namespace mural::experiment {
namespace {

TEST(ReportJsonTest, ASpecNameWithControlCharactersStillMakesValidJson) {
  Report r;
  r.plan = "Singlepass";
  r.spec = "two\nlines\tand \"quotes\" \\ \x01";
  r.opponents = {1};
  r.trials["train"] = 10;
  r.success_rate["retrieval"][1] = 0.5;
  r.rl_last100_mean[1] = 0.25;
  r.rl_last100_std[1] = 0.01;
  const std::string json = ReportJson(r);
  google::protobuf::Struct parsed;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &parsed);
  ASSERT_TRUE(status.ok()) << status.ToString() << "\n" << json;
  EXPECT_EQ(parsed.fields().at("spec").string_value(), r.spec);
  EXPECT_NE(json.find(R"("two\nlines\u0009and \"quotes\" \\ \u0001")"), std::string::npos) << json;
}

}  // namespace
}  // namespace mural::experiment
