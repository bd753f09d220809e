// `mural`'s flags as a user meets them (the real binary, as a process): every command's
// --help with help text for every flag, and a usage error for a bad value, an unknown flag
// or a missing argument: exit 2 and one line on stderr that names the flag.

#include <string>
#include <vector>

#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/flag_output.h"
#include "tests/common/run_bounded.h"

namespace mural {
namespace {

using ::testing::EndsWith;
using testing::Exited;
using ::testing::HasSubstr;
using testing::RunBounded;
using ::testing::StartsWith;

constexpr char kSpec[] = "plans/experiments/singlepass.textpb";
constexpr char kPlan[] = "plans/library/singlepass.mpl";

// Every command of `mural`, groups and leaves.
const std::vector<std::vector<std::string>> kCommands = {{},
                                                         {"plan"},
                                                         {"plan", "check"},
                                                         {"plan", "fmt"},
                                                         {"plan", "merge"},
                                                         {"plan", "stats"},
                                                         {"plan", "hash"},
                                                         {"sim"},
                                                         {"sim", "trace"},
                                                         {"sim", "serve"},
                                                         {"bench"},
                                                         {"bench", "skills"},
                                                         {"agent"},
                                                         {"trainer"},
                                                         {"trial"},
                                                         {"run"},
                                                         {"spec"},
                                                         {"spec", "check"},
                                                         {"job"},
                                                         {"job", "submit"},
                                                         {"job", "list"},
                                                         {"job", "status"},
                                                         {"job", "watch"},
                                                         {"job", "cancel"},
                                                         {"job", "download"},
                                                         {"job", "report"},
                                                         {"workers"},
                                                         {"cluster"},
                                                         {"cluster", "up"}};

std::string PathOf(const std::vector<std::string>& command) {
  return command.empty() ? "mural" : "mural " + absl::StrJoin(command, " ");
}

class MuralFlagsTest : public ::testing::Test {
 protected:
  // Runs `mural ARGS...`: refused as a usage error of `command` (its path).
  void ExpectUsageError(const std::vector<std::string>& args, const std::string& command,
                        const std::string& what) {
    testing::ExpectUsageError(RunBounded(args, dir_), command, what, absl::StrJoin(args, " "));
  }

  testing::ScratchDir scratch_;
  const std::string dir_ = scratch_.path();
};

TEST_F(MuralFlagsTest, EveryCommandPrintsItsHelpWithTextForEveryFlag) {
  for (const std::vector<std::string>& command : kCommands) {
    for (const char* help : {"--help", "-h"}) {
      std::vector<std::string> args = command;
      args.push_back(help);
      const Exited r = RunBounded(args, dir_);
      EXPECT_EQ(r.code, 0) << PathOf(command) << " " << help;
      EXPECT_THAT(r.out, StartsWith("Usage: " + PathOf(command) + " [FLAGS]"));
      EXPECT_EQ(r.err, "");
      const std::map<std::string, std::string> rows = testing::FlagRows(r.out);
      EXPECT_EQ(rows.count("-h,--help"), 1u) << r.out;
      for (const auto& [flag, text] : rows) {
        EXPECT_NE(text, "") << PathOf(command) << ": " << flag << " has no help";
      }
    }
  }
}

TEST_F(MuralFlagsTest, ASubcommandsHelpGivesEachFlagsTypeRangeHelpAndDefault) {
  const std::map<std::string, std::string> run =
      testing::FlagRows(RunBounded({"run", "-h"}, dir_).out);
  EXPECT_EQ(run.at("--threads INT:1..256"),
            "trial threads (default: the machine's cores); never changes results");
  EXPECT_EQ(run.at("--scale FLOAT:(0, 100]"),
            "multiply the spec's trial counts (e.g. 0.1 for a quick run) (default: 1)");
  const std::map<std::string, std::string> trial =
      testing::FlagRows(RunBounded({"trial", "--help"}, dir_).out);
  EXPECT_EQ(trial.at("--opponents INT:0..5"), "opponents on the field (default: 1)");
  EXPECT_EQ(trial.at("--spec FILE"), "experiment spec (required)");
  EXPECT_THAT(trial.at("--mode MODE:{train,retrieval,rl,search}"), EndsWith("(default: train)"));
  const std::map<std::string, std::string> agent =
      testing::FlagRows(RunBounded({"agent", "--help"}, dir_).out);
  EXPECT_EQ(agent.at("--cycles INT:1.."),
            "stop after N cycles of play (not counting those before kick-off)");
  EXPECT_EQ(agent.at("--seed UINT"), "with --plan: case selection seed (default: 1)");
  // A group lists its commands; `help` among them says the same as --help.
  const Exited plan = RunBounded({"plan", "--help"}, dir_);
  EXPECT_THAT(plan.out, HasSubstr("\nCommands:\n  check "));
  EXPECT_EQ(RunBounded({"plan", "help"}, dir_).out, plan.out);
  // --help wins over a bad value on the same command line.
  const Exited bad = RunBounded({"trial", "--mode", "fly", "--help"}, dir_);
  EXPECT_EQ(bad.code, 0);
  EXPECT_THAT(bad.out, StartsWith("Usage: mural trial [FLAGS]"));
}

// Values that are not what a flag takes: no longer read as 0 (strtol), as the largest
// uint64 (strtoull of "-1") or ignored.
TEST_F(MuralFlagsTest, BadValuesExitTwoWithOneLineNamingTheFlag) {
  struct Case {
    std::vector<std::string> args;
    std::string command, what;
  };
  const std::vector<Case> cases = {
      {{"bench", "skills", "--seed", "abc"},
       "mural bench skills",
       "--seed: \"abc\" is not an integer"},
      {{"bench", "skills", "--seed", "-1"},
       "mural bench skills",
       "--seed: \"-1\" is not a non-negative integer"},
      {{"bench", "skills", "--seed", "18446744073709551616"},
       "mural bench skills",
       "--seed: \"18446744073709551616\" is out of range"},
      {{"bench", "skills", "--trials", "0"}, "mural bench skills", "--trials: "},
      {{"sim", "serve", "--port", "0", "--seed", "abc"}, "mural sim serve", "--seed: "},
      {{"sim", "serve", "--port", "0", "--seed", "-1"}, "mural sim serve", "--seed: "},
      {{"sim", "serve", "--port", "65534"}, "mural sim serve", "--port: "},
      {{"agent", "--team", "T", "--port", "1", "--cycles", "0"}, "mural agent", "--cycles: "},
      {{"agent", "--team", "T", "--port", "1", "--cycles", "x"}, "mural agent", "--cycles: "},
      {{"agent", "--team", "T", "--port", "0"}, "mural agent", "--port: "},
      {{"agent", "--team", "T", "--plan", kPlan, "--role", "A", "--seed", "abc"},
       "mural agent",
       "--seed: "},
      {{"agent", "--team", "T", "--behaviour", "dance"}, "mural agent", "--behaviour: "},
      {{"trainer", "--port", "x", "(look)"}, "mural trainer", "--port: "},
      {{"run", kSpec, "--threads", "0"}, "mural run", "--threads: "},
      {{"run", kSpec, "--threads", "x"}, "mural run", "--threads: "},
      {{"run", kSpec, "--scale", "0"}, "mural run", "--scale: "},
      {{"trial", "--spec", kSpec, "--opponents", "6"}, "mural trial", "--opponents: "},
      {{"trial", "--spec", kSpec, "--index", "-1"}, "mural trial", "--index: "},
      {{"trial", "--spec", kSpec, "--mode", "fly"}, "mural trial", "--mode: "},
      {{"trial", "--spec", kSpec, "--server", "localhost"}, "mural trial", "--server: "},
      {{"job", "submit", kSpec, "--scale", "0"}, "mural job submit", "--scale: "},
      {{"job", "status", "x"}, "mural job status", "JOB: "},
      {{"job", "download", "1", "--what", "everything"}, "mural job download", "--what: "},
      {{"cluster", "up", "--workers", "65"}, "mural cluster up", "--workers: "},
      {{"cluster", "up", "--log-level", "loud"},
       "mural cluster up",
       "--log-level: loud not in {trace,debug,info,warn,error,off}"},
      {{"sim", "serve", "--port", "0", "--log-level", "warning"},
       "mural sim serve",
       "--log-level: warning not in {trace,debug,info,warn,error,off}"},
  };
  for (const Case& c : cases) ExpectUsageError(c.args, c.command, c.what);
}

TEST_F(MuralFlagsTest, UnknownFlagsCommandsAndMissingArgumentsExitTwo) {
  for (const std::vector<std::string>& command : kCommands) {
    std::vector<std::string> args = command;
    args.push_back("--frobnicate=3");
    ExpectUsageError(args, PathOf(command), "unknown flag --frobnicate ");
  }
  ExpectUsageError({"plan", "bogus"}, "mural plan", "unknown command 'bogus' ");
  ExpectUsageError({"plan"}, "mural plan", "missing command ");
  ExpectUsageError({}, "mural", "missing command ");
  ExpectUsageError({"plan", "stats"}, "mural plan stats", "FILE is required ");
  ExpectUsageError({"plan", "fmt", kPlan, kPlan}, "mural plan fmt",
                   "unexpected argument 'plans/library/singlepass.mpl' ");
  ExpectUsageError({"plan", "merge", kPlan}, "mural plan merge", "--output is required ");
  ExpectUsageError({"plan", "check", "--quiet=1", kPlan}, "mural plan check",
                   "--quiet takes no value ");
  ExpectUsageError({"trial"}, "mural trial", "--spec is required ");
  ExpectUsageError({"trial", "--spec", kSpec, "--opponents"}, "mural trial", "--opponents: ");
  ExpectUsageError({"trial", "--spec", kSpec, "--server", "127.0.0.1:1", "--log", "x.rcg"},
                   "mural trial", "--log excludes --server ");
  ExpectUsageError({"agent", "--team", "T", "--plan", kPlan}, "mural agent",
                   "--plan requires --role ");
  ExpectUsageError({"agent"}, "mural agent", "--team is required ");
  // What the command line quotes stays on the one line.
  ExpectUsageError({"trial", "--spec", kSpec, "--mode", "a\nb"}, "mural trial", "--mode: a\\x0ab ");
}

// After `--` every word is an argument, even one that looks like a flag.
TEST_F(MuralFlagsTest, DoubleDashEndsTheFlags) {
  const Exited r = RunBounded({"plan", "check", "--", "-q"}, dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "-q: No such file or directory\n");
  const Exited ok = RunBounded({"plan", "check", "--quiet", "--", kPlan}, dir_);
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(ok.out, "");
}

}  // namespace
}  // namespace mural
