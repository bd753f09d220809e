// `mural run` as a user runs it: the files it promises, the same bytes twice and on one or
// two threads, and clear errors for bad flags.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/mural_process.h"

namespace mural {
namespace {

using testing::MuralProcess;
using testing::ReadFile;

int RunInto(const std::string& dir, const std::string& threads) {
  MuralProcess p({"run", "plans/experiments/singlepass.textpb", "--scale", "0.01", "--threads",
                  threads, "--out", dir});
  return p.Wait();
}

TEST(RunCommandTest, WritesTheSameBytesTwiceAndOnAnyThreadCount) {
  const std::string base = ::testing::TempDir() + "/mural_run_test";
  std::filesystem::remove_all(base);
  ASSERT_EQ(RunInto(base + "/a", "2"), 0);
  ASSERT_EQ(RunInto(base + "/b", "2"), 0);
  ASSERT_EQ(RunInto(base + "/c", "1"), 0);
  const std::vector<std::string> files = {"merged.mpl", "report.json",   "report.md",
                                          "curves.svg", "rl-A-1opp.mpl", "rl-B-5opp.mpl"};
  for (const std::string& f : files) {
    const std::string a = ReadFile(base + "/a/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, ReadFile(base + "/b/" + f)) << f << ": run twice";
    EXPECT_EQ(a, ReadFile(base + "/c/" + f)) << f << ": one thread";
  }
  const std::string json = ReadFile(base + "/a/report.json");
  for (const char* key : {"\"plan\": \"Singlepass\"", "\"success_rate\"", "\"rl\": {\"1\":",
                          "\"retrieval\": {\"1\":", "\"search\": {\"1\":", "\"cases\"",
                          "\"t_tests\"", "\"opponents\": \"all\"", "\"trials\": {"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  // 1% of 1000 training trials for each of five counts.
  EXPECT_NE(json.find("\"train\": 50"), std::string::npos) << json;
  EXPECT_NE(ReadFile(base + "/a/curves.svg").find("<polyline"), std::string::npos);
}

TEST(RunCommandTest, BadFlagsAreUsageErrors) {
  EXPECT_EQ(MuralProcess({"run", "plans/experiments/singlepass.textpb", "--scale", "0"}).Wait(), 2);
  EXPECT_EQ(MuralProcess({"run", "plans/experiments/singlepass.textpb", "--threads", "x"}).Wait(),
            2);
  EXPECT_EQ(MuralProcess({"run", "no/such/spec.textpb"}).Wait(), 2);
  EXPECT_EQ(MuralProcess({"run"}).Wait(), 2);
}

}  // namespace
}  // namespace mural
