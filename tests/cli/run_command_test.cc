// `mural run` as a user runs it: the files it promises, the same bytes twice and on one or
// two threads, and clear errors for bad flags.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/mural_process.h"
#include "tests/common/run_bounded.h"

namespace mural {
namespace {

using testing::Exited;
using ::testing::HasSubstr;
using testing::MuralProcess;
using ::testing::Not;
using testing::ReadFile;
using testing::RunBounded;

// A scratch directory, removed afterwards.
class RunCommandInputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/mural_run_inputs_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    testing::WriteFile(dir_ + "/user.token", "user-token-for-tests-0123456789\n");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // `mural job submit ARGS...` against a coordinator that is not there: it must stop before
  // it would connect.
  std::vector<std::string> Submit(std::vector<std::string> args) {
    args.insert(args.begin(), {"job", "submit"});
    args.insert(args.end(), {"--coordinator", "127.0.0.1:1", "--token-file", dir_ + "/user.token"});
    return args;
  }

  std::string dir_;
};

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

// §6.1 item 2 in `mural run`: a spec with refine_rounds writes each round's plan and the
// refinement table, the same bytes on one thread as on two.
TEST(RunCommandTest, RefinementRoundsWriteTheirPlansAndTableOnAnyThreadCount) {
  const std::string base = ::testing::TempDir() + "/mural_run_refine_test";
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  std::string spec = ReadFile("plans/experiments/singlepass.textpb");
  const std::string from = "plan_file: \"../library/singlepass.mpl\"";
  ASSERT_NE(spec.find(from), std::string::npos);
  spec.replace(
      spec.find(from), from.size(),
      "plan_file: \"" + std::filesystem::absolute("plans/library/singlepass.mpl").string() + "\"");
  testing::WriteFile(base + "/refine.textpb", spec + "refine_rounds: 2\n");
  for (const char* threads : {"2", "1"}) {
    MuralProcess p({"run", base + "/refine.textpb", "--scale", "0.01", "--threads", threads,
                    "--out", base + "/t" + threads});
    ASSERT_EQ(p.Wait(), 0) << threads;
  }
  for (const char* f : {"merged.mpl", "refined-1.mpl", "refined-2.mpl", "report.json", "report.md",
                        "rl-A-1opp.mpl"}) {
    const std::string two = ReadFile(base + "/t2/" + f);
    EXPECT_FALSE(two.empty()) << f;
    EXPECT_EQ(two, ReadFile(base + "/t1/" + f)) << f;
  }
  const std::string md = ReadFile(base + "/t2/report.md");
  EXPECT_THAT(md, HasSubstr("## Refinement (§6.1 item 2)"));
  EXPECT_THAT(md, HasSubstr("\n| 2 | "));
  EXPECT_THAT(md, HasSubstr("Refined retrieval vs Retrieval"));
  EXPECT_THAT(ReadFile(base + "/t2/report.json"), HasSubstr("\"refinement\": ["));
}

TEST(RunCommandTest, BadFlagsAreUsageErrors) {
  EXPECT_EQ(MuralProcess({"run", "plans/experiments/singlepass.textpb", "--scale", "0"}).Wait(), 2);
  EXPECT_EQ(MuralProcess({"run", "plans/experiments/singlepass.textpb", "--threads", "x"}).Wait(),
            2);
  EXPECT_EQ(MuralProcess({"run", "no/such/spec.textpb"}).Wait(), 2);
  EXPECT_EQ(MuralProcess({"run"}).Wait(), 2);
}

// A spec asking for more trials than the limits allow (it once grew `mural run` to GBs):
// refused before anything runs, naming the field and the limit.
TEST_F(RunCommandInputsTest, RunRefusesAJobBeyondTheLimits) {
  std::string spec = testing::ReadFile("plans/experiments/singlepass.textpb");
  const std::string from = "training_trials: 1000";
  ASSERT_NE(spec.find(from), std::string::npos);
  spec.replace(spec.find(from), from.size(), "training_trials: 2147483647");
  const std::string plan_from = "plan_file: \"../library/singlepass.mpl\"";
  ASSERT_NE(spec.find(plan_from), std::string::npos);
  spec.replace(
      spec.find(plan_from), plan_from.size(),
      "plan_file: \"" + std::filesystem::absolute("plans/library/singlepass.mpl").string() + "\"");
  testing::WriteFile(dir_ + "/huge.textpb", spec);
  const Exited r = RunBounded({"run", dir_ + "/huge.textpb", "--out", dir_ + "/out"}, dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(
      r.err.find("training_trials 2147483647 (after --scale) x 5 opponent counts = 10737418235 "
                 "training trials, over the limit of 10000000 per phase"),
      std::string::npos)
      << r.err;
}

// `mural spec check` says per role which first-step conditions hold at kick-off and whom
// its player sees while looking around; `mural run` and `mural job submit` refuse a spec
// that cannot start (before anything is written or sent) unless told --skip-start-check.
// Here Givengo's B stands behind A (A faces 56 degrees, B is 10 m away at 180): it is not in
// A's region for it, and A, turning its neck to +-60 with a +-45 view, never sees it.
TEST_F(RunCommandInputsTest, ASpecThatCannotStartIsRefusedAndExplained) {
  const std::string plan = std::filesystem::absolute("plans/library/givengo.mpl").string();
  std::string spec = testing::ReadFile("plans/experiments/givengo.textpb");
  auto replace = [&](std::string& text, const std::string& from, const std::string& to) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  };
  replace(spec, "plan_file: \"../library/givengo.mpl\"", "plan_file: \"" + plan + "\"");
  std::string behind = spec;
  replace(behind, "team { role: \"B\" pose { x: -12 y: 1 body: 225 } }",
          "team { role: \"B\" pose { x: -30 y: -5 body: 0 } }");
  testing::WriteFile(dir_ + "/behind.textpb", behind);
  std::string holder = spec;
  replace(holder, "ball_holder: \"A\"", "ball_holder: \"B\"");
  testing::WriteFile(dir_ + "/holder.textpb", holder);
  testing::WriteFile(dir_ + "/good.textpb", spec);

  const Exited check = RunBounded({"spec", "check", dir_ + "/behind.textpb"}, dir_);
  EXPECT_EQ(check.code, 1) << check.err;
  EXPECT_THAT(check.out, HasSubstr("cannot start step 10 at kick-off"));
  EXPECT_THAT(check.out,
              HasSubstr("    fails   (in-rectangle-rel B 5.96 -2.63 8.74 -6.8 12.9 -4.02 "
                        "10.12 0.14)  " +
                        plan + ":14:9\n"));
  EXPECT_THAT(check.out, HasSubstr("    looking around it sees no teammate (never B); it binds no "
                                   "role\n    problem: its first-step conditions do not all hold "
                                   "at kick-off; it never sees B while looking around; no role "
                                   "binds\n"));
  const Exited json = RunBounded({"spec", "check", "--json", dir_ + "/behind.textpb"}, dir_);
  EXPECT_EQ(json.code, 1);
  EXPECT_THAT(json.out, HasSubstr("\"can_start\":false"));
  EXPECT_THAT(json.out, HasSubstr("\"never_sees\":[\"B\"]"));

  // The ball at B's feet: A's (has-ball A) and B's (not (has-ball B)) fail.
  const Exited held = RunBounded({"spec", "check", dir_ + "/holder.textpb"}, dir_);
  EXPECT_EQ(held.code, 1);
  EXPECT_THAT(held.out, HasSubstr("    fails   (has-ball A)  " + plan + ":13:9\n"));
  EXPECT_THAT(held.out, HasSubstr("    fails   (not (has-ball B))  " + plan + ":17:9\n"));

  const Exited good = RunBounded({"spec", "check", dir_ + "/good.textpb"}, dir_);
  EXPECT_EQ(good.code, 0) << good.out;
  EXPECT_THAT(good.out, HasSubstr("the start satisfies step 10 at kick-off"));
  EXPECT_THAT(good.out, Not(HasSubstr("problem:")));
  // docs/worker.md's worked example of a new plan's spec starts as the page says.
  const Exited example = RunBounded({"spec", "check", "docs/examples/dribblepass.textpb"}, dir_);
  EXPECT_EQ(example.code, 0) << example.out;
  EXPECT_THAT(example.out, HasSubstr("looking around it sees B; it binds role A"));
  EXPECT_THAT(example.out, HasSubstr("looking around it sees A; it binds role B"));

  const Exited run = RunBounded({"run", dir_ + "/behind.textpb", "--out", dir_ + "/out"}, dir_);
  EXPECT_EQ(run.code, 1);
  EXPECT_THAT(run.err, HasSubstr("mural run: " + dir_ +
                                 "/behind.textpb: the start cannot "
                                 "satisfy the plan's first step (every trial would fail); "
                                 "--skip-start-check runs it anyway\n"));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/out"));
  const Exited submit = RunBounded(Submit({dir_ + "/behind.textpb"}), dir_);
  EXPECT_EQ(submit.code, 1);
  EXPECT_THAT(submit.err, HasSubstr("mural job submit: " + dir_ +
                                    "/behind.textpb: the start "
                                    "cannot satisfy"));

  // Told to, it runs: every trial fails, and the report says why.
  const Exited forced = RunBounded({"run", dir_ + "/behind.textpb", "--scale", "0.01",
                                    "--skip-start-check", "--out", dir_ + "/out"},
                                   dir_);
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_THAT(testing::ReadFile(dir_ + "/out/report.md"), HasSubstr("## Why roles failed"));
}

// A FIFO (which blocked every command before), /dev/zero (which they read until memory ran
// out) and a directory: each of the three commands that take a spec exits 2 at once and
// says why.
TEST_F(RunCommandInputsTest, SpecsThatAreNotRegularFilesExitTwoAtOnce) {
  const std::string fifo = dir_ + "/spec.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string directory = dir_ + "/specs";
  std::filesystem::create_directories(directory);
  for (const auto& [spec, reason] :
       std::vector<std::pair<std::string, std::string>>{{fifo, ": not a regular file"},
                                                        {"/dev/zero", ": not a regular file"},
                                                        {directory, ": is a directory"}}) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"run", spec, "--out", dir_ + "/out"},
          std::vector<std::string>{"trial", "--spec", spec}, Submit({spec})}) {
      // RunBounded kills a command that has not exited after 10 s (code -1): a hang fails.
      const Exited r = RunBounded(args, dir_);
      EXPECT_EQ(r.code, 2) << args[0] << " " << spec << ": " << r.err;
      EXPECT_EQ(r.err, spec + reason + "\n") << args[0];
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/out"));
}

// The client's token file and the cluster file `mural cluster up` records are read the same
// way: a FIFO or a directory is refused at once (a FIFO token used to block `mural job`).
TEST_F(RunCommandInputsTest, JobTokenAndClusterFilesThatAreNotFilesExitTwo) {
  const std::string fifo = dir_ + "/token.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& token : {fifo, dir_}) {
    const Exited r =
        RunBounded({"job", "list", "--coordinator", "127.0.0.1:1", "--token-file", token}, dir_);
    EXPECT_EQ(r.code, 2) << token;
    EXPECT_THAT(r.err,
                HasSubstr(token + (token == fifo ? ": not a regular file" : ": is a directory")));
  }
  // A state directory whose "cluster" file is a FIFO.
  std::filesystem::create_directories(dir_ + "/state");
  ASSERT_EQ(::mkfifo((dir_ + "/state/cluster").c_str(), 0600), 0);
  const Exited r = RunBounded(
      {"job", "list", "--state-dir", dir_ + "/state", "--token-file", dir_ + "/user.token"}, dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr(dir_ + "/state/cluster: not a regular file"));
}

// `mural run --scale` and `mural job submit --scale` share one parser: the same values are
// refused with the same message (submit used to send 0 and "nan" on to the coordinator).
TEST_F(RunCommandInputsTest, ScaleHasOneRuleForRunAndSubmit) {
  const std::string spec = "plans/experiments/singlepass.textpb";
  for (const std::string scale : {"0", "-1", "nan", "inf", "1x", "", "101"}) {
    const std::string why = ": --scale: \"" + scale + "\" is not a number in (0, 100]";
    const Exited run = RunBounded({"run", spec, "--scale", scale, "--out", dir_ + "/out"}, dir_);
    EXPECT_EQ(run.code, 2) << "'" << scale << "'";
    EXPECT_EQ(run.err, "mural run" + why + " (see 'mural run --help')\n") << scale;
    const Exited submit = RunBounded(Submit({spec, "--scale", scale}), dir_);
    EXPECT_EQ(submit.code, 2) << "'" << scale << "'";
    EXPECT_EQ(submit.err, "mural job submit" + why + " (see 'mural job submit --help')\n") << scale;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/out"));
}

// A repository spec names its plan relative to itself, so `mural run` works from any
// working directory, with the bytes it writes from the repository root.
TEST_F(RunCommandInputsTest, RunWorksFromAnotherWorkingDirectory) {
  const std::string root = std::filesystem::current_path();
  const std::string spec = root + "/plans/experiments/singlepass.textpb";
  const Exited elsewhere =
      RunBounded({"run", spec, "--scale", "0.01", "--threads", "2", "--out", "out"}, dir_, dir_,
                 std::chrono::seconds(120));
  ASSERT_EQ(elsewhere.code, 0) << elsewhere.err;
  ASSERT_EQ(RunInto(dir_ + "/from-root", "2"), 0);
  for (const char* f : {"merged.mpl", "report.json", "rl-A-1opp.mpl"}) {
    const std::string got = ReadFile(dir_ + "/out/" + f);
    EXPECT_FALSE(got.empty()) << f;
    EXPECT_EQ(got, ReadFile(dir_ + "/from-root/" + f)) << f;
  }
  // The spec's plan_file is "../library/singlepass.mpl": not a path from the working directory.
  const Exited trial =
      RunBounded({"trial", "--spec", spec, "--index", "1"}, dir_, dir_, std::chrono::seconds(60));
  EXPECT_EQ(trial.code, 0) << trial.err;
}

}  // namespace
}  // namespace mural
