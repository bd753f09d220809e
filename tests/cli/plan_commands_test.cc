// `mural plan ...` end to end: the real binary, real files, exit codes and output.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "plans/parser.h"
#include "tests/common/run_bounded.h"

namespace mural {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class PlanCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/mural_cli_test.XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // `mural ARGS...` to its end (killed, and the test failed, after a minute).
  Result Run(std::vector<std::string> args) {
    const testing::Exited e =
        testing::RunBounded(std::move(args), dir_, "", std::chrono::seconds(60));
    return Result{e.code, e.out, e.err};
  }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  std::string dir_;
};

const std::vector<std::string> kLibrary = {
    "plans/library/centerpass.mpl", "plans/library/givengo.mpl", "plans/library/singlepass.mpl",
    "plans/library/uefa_fourwaypass.mpl", "plans/library/interceptball.mpl"};

TEST_F(PlanCommandsTest, CheckAcceptsTheWholeLibrary) {
  std::vector<std::string> args = {"plan", "check"};
  args.insert(args.end(), kLibrary.begin(), kLibrary.end());
  Result r = Run(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("plans/library/givengo.mpl: ok (plan Givengo, 3 steps, 0 cases)"));
  EXPECT_EQ(r.err, "");
}

TEST_F(PlanCommandsTest, CheckReportsErrorsWithLocationAndExitsOne) {
  const std::string bad = Write("bad.mpl",
                                "(plan P\n  (step 1\n    (precondition (role A -1 (kick A)))\n"
                                "    (postcondition (role A -1))))\n");
  Result r = Run({"plan", "check", "plans/library/givengo.mpl", bad});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, StartsWith(bad + ":3:30: error: unknown condition 'kick'"));
}

TEST_F(PlanCommandsTest, MissingFileAndUnknownFlagExitTwo) {
  Result missing = Run({"plan", "check", dir_ + "/nope.mpl"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("nope.mpl: No such file or directory"));
  Result flag = Run({"plan", "fmt", "--frobnicate", "plans/library/givengo.mpl"});
  EXPECT_EQ(flag.exit_code, 2);
  EXPECT_EQ(flag.err, "mural plan fmt: unknown flag --frobnicate (see 'mural plan fmt --help')\n");
  Result cmd = Run({"plan", "bogus"});
  EXPECT_EQ(cmd.exit_code, 2);
  Result none = Run({"plan", "stats"});
  EXPECT_EQ(none.exit_code, 2);
  Result no_output = Run({"plan", "merge", "plans/library/givengo.mpl"});
  EXPECT_EQ(no_output.exit_code, 2);
}

// A directory or a device is an input that cannot be read: exit 2, like a missing file (it
// used to be exit 1, as if it were a plan that did not parse).
TEST_F(PlanCommandsTest, DirectoriesAndDevicesExitTwo) {
  Result dir = Run({"plan", "check", dir_});
  EXPECT_EQ(dir.exit_code, 2);
  EXPECT_EQ(dir.err, dir_ + ": is a directory\n");
  Result zero = Run({"plan", "fmt", "/dev/zero"});
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_EQ(zero.err, "/dev/zero: not a regular file\n");
}

TEST_F(PlanCommandsTest, HelpOnEveryLevel) {
  for (std::vector<std::string> args : {std::vector<std::string>{"--help"},
                                        {"plan", "--help"},
                                        {"plan", "check", "--help"},
                                        {"plan", "fmt", "-h"},
                                        {"plan", "merge", "--help"},
                                        {"plan", "stats", "--help"},
                                        {"plan", "hash", "--help"}}) {
    Result r = Run(args);
    EXPECT_EQ(r.exit_code, 0) << args.back();
    EXPECT_THAT(r.out, StartsWith("Usage: mural"));
  }
}

TEST_F(PlanCommandsTest, FmtIsCanonicalAndInPlaceRewrites) {
  Result r = Run({"plan", "fmt", "tests/plans/testdata/givengo_trained_appendix_b.mpl"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("(plan Givengo\n  (success 685)\n  (failure 381)\n"));
  const std::string copy = Write("copy.mpl", r.out);
  Result again = Run({"plan", "fmt", "--in-place", copy});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(ReadAll(copy), r.out);  // the canonical form is a fixed point

  const std::string messy = Write("messy.mpl",
                                  "(plan P (step 1 (precondition (role A -1))"
                                  "(postcondition (role A -1))))");
  ASSERT_EQ(Run({"plan", "fmt", "-i", messy}).exit_code, 0);
  EXPECT_THAT(ReadAll(messy), StartsWith("(plan P\n  (step 1\n    (precondition\n"));
}

TEST_F(PlanCommandsTest, FmtOfABadFileLeavesItUntouched) {
  const std::string text = "(plan P (step 1 (precondition (role A -1)) (postcondition)";
  const std::string bad = Write("bad.mpl", text);
  Result r = Run({"plan", "fmt", "--in-place", bad});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(ReadAll(bad), text);
}

TEST_F(PlanCommandsTest, MergeWritesADeduplicatedPlan) {
  const std::string b = "tests/plans/testdata/givengo_trained_appendix_b.mpl";
  const std::string out = dir_ + "/merged.mpl";
  Result r = Run({"plan", "merge", "-o", out, b, b});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "merged 2 plans: 24 cases -> 12 unique\n");
  absl::StatusOr<plans::Plan> merged = plans::ParsePlanFile(out);
  ASSERT_TRUE(merged.ok()) << merged.status();
  EXPECT_EQ(merged->CaseCount(), 12u);
  EXPECT_EQ(merged->success, 2 * 685);

  Result mismatch = Run({"plan", "merge", "-o", out, b, "plans/library/singlepass.mpl"});
  EXPECT_EQ(mismatch.exit_code, 1);
  EXPECT_THAT(mismatch.err, HasSubstr("is plan Singlepass, but"));
  // Appendix B lists step 10's postcondition for B in another order than Appendix A:
  // the skeletons differ, so the two do not merge (and the output is not touched).
  const std::string before = ReadAll(out);
  Result reordered = Run({"plan", "merge", "-o", out, b, "plans/library/givengo.mpl"});
  EXPECT_EQ(reordered.exit_code, 1);
  EXPECT_THAT(reordered.err, HasSubstr("differs from " + b + " in step 10"));
  EXPECT_EQ(ReadAll(out), before);
}

// §6.1 item 3: Appendix B's plan and a copy whose (7 -2) dribble took other points in the same
// 3 m cells (6.75 0.75 and 6.9 0.3 both in [6, 9) x [0, 3); 6.75 -2.25 and 6.2 -2.9 in
// [6, 9) x [-3, 0)). The plain merge keeps both dribbles, --generalize 3 one.
TEST_F(PlanCommandsTest, MergeGeneralizeMakesOneCaseOfDribblesThroughTheSameCells) {
  const std::string b = "tests/plans/testdata/givengo_trained_appendix_b.mpl";
  std::string text = ReadAll(b);
  const std::string from = "(dribble-ball-rel A 6.75 0.75 6.75 -2.25)";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "(dribble-ball-rel A 6.9 0.3 6.2 -2.9)");
  const std::string other = Write("other.mpl", text);
  const std::string out = dir_ + "/merged.mpl";

  Result plain = Run({"plan", "merge", "-o", out, b, other});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(plain.err, "merged 2 plans: 24 cases -> 13 unique\n");

  Result general = Run({"plan", "merge", "--generalize", "3", "-o", out, b, other});
  ASSERT_EQ(general.exit_code, 0) << general.err;
  EXPECT_EQ(general.err, "merged 2 plans: 24 cases -> 12 unique\n");
  // The member with the smaller values (6.75 < 6.9) is kept, with both inputs' counts.
  EXPECT_THAT(ReadAll(out), HasSubstr("(dribble-ball-rel A 6.75 0.75 6.75 -2.25)"));
  EXPECT_THAT(ReadAll(out), HasSubstr("(success 46)"));

  const std::string before = ReadAll(out);
  Result zero = Run({"plan", "merge", "--generalize", "0", "-o", out, b});
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_THAT(zero.err, HasSubstr("--generalize"));
  EXPECT_EQ(ReadAll(out), before);
}

TEST_F(PlanCommandsTest, StatsTableAndJson) {
  const std::string b = "tests/plans/testdata/givengo_trained_appendix_b.mpl";
  Result table = Run({"plan", "stats", b});
  ASSERT_EQ(table.exit_code, 0);
  EXPECT_THAT(table.out, HasSubstr("10     A             6        789         46\n"));
  Result json = Run({"plan", "stats", "--json", b});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_THAT(json.out, HasSubstr("\"plan\": \"Givengo\""));
  EXPECT_THAT(json.out, HasSubstr("\"cases\": \"12\""));  // int64 is a JSON string in proto3
  EXPECT_THAT(json.out, HasSubstr("\"hash\": \"sha256:"));
}

TEST_F(PlanCommandsTest, HashMatchesTheCanonicalText) {
  Result fmt = Run({"plan", "fmt", "plans/library/singlepass.mpl"});
  Result hash = Run({"plan", "hash", "plans/library/singlepass.mpl"});
  ASSERT_EQ(hash.exit_code, 0);
  const std::string copy = Write("singlepass.mpl", fmt.out);
  Result hash_copy = Run({"plan", "hash", copy});
  EXPECT_EQ(hash.out.substr(0, 71), hash_copy.out.substr(0, 71));
}

}  // namespace
}  // namespace mural

namespace mural {
namespace {

// A failed trial says, per spec role, the step and why, in text and JSON. This plan's first
// step wants A 30 m ahead of itself: no role ever binds, and the 3-cycle timeout ends it.
TEST_F(PlanCommandsTest, AFailedTrialSaysPerSpecRoleWhereAndWhy) {
  const std::string plan = ::testing::TempDir() + "/unbindable.mpl";
  std::ofstream(plan) << R"((plan Unbindable
  (step 1
    (precondition (timeout 3)
      (role A -1 (in-rectangle-rel A 30 -1 31 -1 31 1 30 1)))
    (postcondition (timeout 10)
      (role A -1 (has-ball A)))))
)";
  const std::vector<std::string> args = {
      "trial", "--spec", "plans/experiments/singlepass.textpb", "--mode", "search", "--plan", plan};
  Result text = Run(args);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out,
              HasSubstr("  role A (bound none): failed at step 1: role never bound, 0 cases "
                        "retained\n  role B (bound none): failed at step 1: role never bound"));
  std::vector<std::string> json_args = args;
  json_args.push_back("--json");
  Result json = Run(json_args);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_THAT(json.out, HasSubstr("{\"spec_role\":\"B\",\"role\":\"\",\"success\":false,"
                                  "\"failed_step\":1,\"reason\":\"role_never_bound\""));
}

// `mural trial` and the other --json outputs: the same bytes on every run.
TEST_F(PlanCommandsTest, TrialTwiceGivesTheSameBytes) {
  const std::vector<std::string> args = {"trial",  "--spec",  "plans/experiments/singlepass.textpb",
                                         "--mode", "train",   "--opponents",
                                         "1",      "--index", "2",
                                         "--json"};
  Result a = Run(args), b = Run(args);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_THAT(a.out, StartsWith("{\"success\":"));
  EXPECT_THAT(a.out, HasSubstr("\"agents\":[{\"spec_role\":\"A\",\"role\":\"A\""));
  EXPECT_THAT(a.out, HasSubstr("\"cases\":["));
  Result bad = Run({"trial", "--spec", "plans/experiments/singlepass.textpb", "--mode", "fly"});
  EXPECT_EQ(bad.exit_code, 2);
  // An empty or partly numeric value is no number (an empty one used to count as 0); the
  // error names the flag.
  for (const std::string flag : {"--opponents", "--index"}) {
    for (const std::string value : {"", "1x", " 1", "+1"}) {
      Result r = Run({"trial", "--spec", "plans/experiments/singlepass.textpb", flag, value});
      EXPECT_EQ(r.exit_code, 2) << flag << " '" << value << "'";
      EXPECT_EQ(r.err, "mural trial: " + flag + ": \"" + value +
                           "\" is not an integer (see 'mural trial --help')\n");
    }
  }
  Result skills1 = Run({"bench", "skills", "--trials", "3", "--json"});
  Result skills2 = Run({"bench", "skills", "--trials", "3", "--json"});
  ASSERT_EQ(skills1.exit_code, 0);
  EXPECT_EQ(skills1.out, skills2.out);
  EXPECT_THAT(skills1.out, StartsWith("{\"localization_error_mean_m\":"));
}

}  // namespace
}  // namespace mural

namespace mural {
namespace {

// The pipeline by hand: training trials write their plan with cases only when the whole
// team succeeded; the files merge without duplicates; retrieval then uses those cases.
TEST_F(PlanCommandsTest, SuccessfulTrainingTrialsWriteCasesThatMergeAndAreRetrieved) {
  const std::string spec = "plans/experiments/singlepass.textpb";
  std::vector<std::string> merge = {"plan", "merge", "-o", dir_ + "/merged.mpl"};
  int successes = 0, failures = 0;
  for (int i = 0; i < 6; ++i) {
    const std::string out = dir_ + "/trained" + std::to_string(i) + ".mpl";
    Result r = Run({"trial", "--spec", spec, "--mode", "train", "--opponents", "2", "--index",
                    std::to_string(i), "--cases-out", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const bool success = r.out.find(": success in ") != std::string::npos;
    EXPECT_EQ(std::filesystem::exists(out), success) << r.out;
    if (success) {
      ++successes;
      merge.push_back(out);
      EXPECT_THAT(ReadAll(out), HasSubstr("(case ")) << out;
    } else {
      ++failures;
    }
  }
  // With two opponents indexes 4 and 5 fail and the rest succeed: both kinds are seen.
  EXPECT_GE(failures, 1);
  ASSERT_GE(successes, 3);
  Result merged = Run(merge);
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  Result applied = Run({"trial", "--spec", spec, "--mode", "retrieval", "--plan",
                        dir_ + "/merged.mpl", "--opponents", "1", "--index", "1", "--json"});
  ASSERT_EQ(applied.exit_code, 0) << applied.err;
  EXPECT_THAT(applied.out, HasSubstr("\"used_case\":"));
  // Search and retrieval runs never write cases.
  Result search = Run({"trial", "--spec", spec, "--mode", "search", "--opponents", "1",
                       "--cases-out", dir_ + "/none.mpl"});
  EXPECT_EQ(search.exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/none.mpl"));
}

}  // namespace
}  // namespace mural
