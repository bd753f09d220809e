// base/flags.h: strict integers, and the exit contract of Run and Parse on a small app of
// two levels (its help on stdout, one-line errors on stderr, the action's exit code).
#include "base/flags.h"

#include <cstdint>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mural::flags {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(ParseIntegerTest, TakesDecimalDigitsOnly) {
  EXPECT_EQ(ParseInteger<int>("7"), 7);
  EXPECT_EQ(ParseInteger<int>("-3"), -3);
  EXPECT_EQ(ParseInteger<int>("007"), 7);  // decimal, not octal
  EXPECT_EQ(ParseInteger<uint64_t>("18446744073709551615"), UINT64_MAX);
  for (const char* bad : {"", " 1", "1 ", "+1", "0x10", "1x", "1e3", "1.0", "-"}) {
    EXPECT_EQ(ParseInteger<int>(bad), std::nullopt) << "'" << bad << "'";
  }
  EXPECT_EQ(ParseInteger<uint64_t>("-1"), std::nullopt);
  EXPECT_EQ(ParseInteger<int>("2147483648"), std::nullopt);
}

TEST(IntegerErrorTest, SaysWhyAValueIsNoInteger) {
  EXPECT_EQ(IntegerError("abc", true), "\"abc\" is not an integer");
  EXPECT_EQ(IntegerError("-1", false), "\"-1\" is not a non-negative integer");
  EXPECT_EQ(IntegerError("99999999999", true), "\"99999999999\" is out of range");
  EXPECT_EQ(IntegerError("a\nb", true), "\"a\\nb\" is not an integer");
}

// std::cout and std::cerr into strings while alive.
class Captured {
 public:
  Captured() : out_(std::cout.rdbuf(out.rdbuf())), err_(std::cerr.rdbuf(err.rdbuf())) {}
  ~Captured() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
  }
  std::stringstream out, err;

 private:
  std::streambuf* out_;
  std::streambuf* err_;
};

// `tool` with the group `cmd`, whose command `go` takes --count 1..5, --json and FILE, and
// returns 1 when --json is given.
class RunTest : public ::testing::Test {
 protected:
  int Run(std::vector<const char*> args) {
    CLI::App app("A tool.", "tool");
    Configure(app);
    CLI::App& cmd = *app.add_subcommand("cmd", "Commands.");
    CLI::App& go = *cmd.add_subcommand("go", "Go somewhere.");
    AddInteger(go, "--count", count, "how many times", true)->check(InRange(1, 5));
    go.add_flag("--json", json, "print JSON");
    go.add_option("FILE", file, "where to go")->required();
    OnRun(go, [this] {
      ++runs;
      return json ? kExitFailure : kExitOk;
    });
    Group(cmd);
    Group(app);
    args.insert(args.begin(), "tool");
    Captured captured;
    const int code = flags::Run(app, static_cast<int>(args.size()), args.data());
    out = captured.out.str();
    err = captured.err.str();
    return code;
  }

  int count = 2;
  bool json = false;
  std::string file;
  int runs = 0;
  std::string out, err;
};

TEST_F(RunTest, RunsTheChosenCommandWithItsFlagsAndReturnsItsCode) {
  EXPECT_EQ(Run({"cmd", "go", "--count", "3", "here"}), kExitOk);
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(count, 3);
  EXPECT_EQ(file, "here");
  EXPECT_EQ(Run({"cmd", "go", "--count=004", "--json", "there"}), kExitFailure);
  EXPECT_EQ(count, 4);
  json = false;
  EXPECT_EQ(Run({"cmd", "go", "--count", "2", "x", "--count", "5"}), kExitOk);
  EXPECT_EQ(count, 5);  // the last of a flag given twice
  EXPECT_EQ(out + err, "");
}

TEST_F(RunTest, UsageErrorsAreOneLineNamingTheFlagAndExitTwo) {
  const std::vector<std::pair<std::vector<const char*>, std::string>> cases = {
      {{"cmd", "go", "--count", "0", "f"}, "tool cmd go: --count: Value 0 not in range 1 to 5"},
      {{"cmd", "go", "--count", "+1", "f"}, "tool cmd go: --count: \"+1\" is not an integer"},
      {{"cmd", "go", "--count", "f"}, "tool cmd go: --count: \"f\" is not an integer"},
      {{"cmd", "go", "--frob", "f"}, "tool cmd go: unknown flag --frob"},
      {{"cmd", "go", "--json=0", "f"}, "tool cmd go: --json takes no value"},
      {{"cmd", "go", "f", "g"}, "tool cmd go: unexpected argument 'g'"},
      {{"cmd", "go"}, "tool cmd go: FILE is required"},
      {{"cmd", "stop"}, "tool cmd: unknown command 'stop'"},
      {{"cmd"}, "tool cmd: missing command"},
      {{}, "tool: missing command"},
  };
  for (const auto& [args, message] : cases) {
    const std::string path = message.substr(0, message.find(':'));
    EXPECT_EQ(Run(args), kExitUsage) << message;
    EXPECT_EQ(err, message + " (see '" + path + " --help')\n");
    EXPECT_EQ(out, "");
  }
  EXPECT_EQ(runs, 0);
}

TEST_F(RunTest, HelpAtEveryLevelExitsZero) {
  EXPECT_EQ(Run({"--help"}), kExitOk);
  EXPECT_THAT(out, StartsWith("Usage: tool [FLAGS] COMMAND\n\nA tool.\n"));
  EXPECT_THAT(out, HasSubstr("\nCommands:\n  cmd "));
  EXPECT_EQ(Run({"cmd", "go", "-h"}), kExitOk);
  EXPECT_THAT(out, StartsWith("Usage: tool cmd go [FLAGS] FILE\n\nGo somewhere.\n"));
  EXPECT_THAT(out, HasSubstr("\nArguments:\n  FILE                        where to go\n"));
  EXPECT_THAT(out, HasSubstr("  --count INT:1..5            how many times (default: 2)\n"));
  const std::string go_help = out;
  EXPECT_EQ(Run({"cmd", "go", "--count", "9", "--help"}), kExitOk);  // help wins
  EXPECT_EQ(out, go_help);
  EXPECT_EQ(Run({"cmd", "help"}), kExitOk);
  EXPECT_THAT(out, StartsWith("Usage: tool cmd [FLAGS] COMMAND\n"));
  EXPECT_EQ(err, "");
  EXPECT_EQ(runs, 0);
}

TEST(ParseTest, GoesOnWithGoodFlagsAndChecksRanges) {
  CLI::App app("A daemon.", "daemon");
  Configure(app);
  int64_t limit = 10;
  AddInteger(app, "--limit", limit, "the limit", true)->check(AtLeast<int64_t>(1));
  const char* good[] = {"daemon", "--limit", "7"};
  EXPECT_EQ(Parse(app, 3, good), std::nullopt);
  EXPECT_EQ(limit, 7);
  Captured captured;
  const char* bad[] = {"daemon", "--limit", "0"};
  EXPECT_EQ(Parse(app, 3, bad), kExitUsage);
  EXPECT_EQ(captured.err.str(), "daemon: --limit: Value 0 is less than 1 (see 'daemon --help')\n");
  EXPECT_EQ(UsageError(app, "two\nlines"), kExitUsage);
  EXPECT_THAT(captured.err.str(), HasSubstr("daemon: two\\x0alines (see 'daemon --help')\n"));
}

TEST(AddChoiceTest, StoresTheValueOfTheNameGivenAndRefusesOthersListingAll) {
  enum class Speed { kSlow, kFast };
  Speed speed = Speed::kFast;
  CLI::App app("A daemon.", "daemon");
  Configure(app);
  AddChoice(app, "--speed", speed, {{"slow", Speed::kSlow}, {"fast", Speed::kFast}}, "SPEED",
            "how fast");
  EXPECT_THAT(app.help(), HasSubstr("  --speed SPEED:{slow,fast}   how fast (default: fast)\n"));
  const char* slow[] = {"daemon", "--speed", "slow"};
  EXPECT_EQ(Parse(app, 3, slow), std::nullopt);
  EXPECT_EQ(speed, Speed::kSlow);
  Captured captured;
  const char* bad[] = {"daemon", "--speed", "Fast"};
  EXPECT_EQ(Parse(app, 3, bad), kExitUsage);
  EXPECT_EQ(captured.err.str(), "daemon: --speed: Fast not in {slow,fast} (see 'daemon --help')\n");
  EXPECT_EQ(speed, Speed::kSlow);
}

TEST(ParseTest, InRangeOrTakesTheWordOrAnIntegerInRange) {
  for (const auto& [given, kept] : std::vector<std::pair<std::string, std::string>>{
           {"auto", "auto"}, {"4", "4"}, {"007", "007"}, {"4096", "4096"}}) {
    CLI::App app("A daemon.", "daemon");
    Configure(app);
    std::string threads;
    app.add_option("--threads", threads, "threads")->check(InRangeOr(1, 4096, "auto"));
    const char* argv[] = {"daemon", "--threads", given.c_str()};
    EXPECT_EQ(Parse(app, 3, argv), std::nullopt) << given;
    EXPECT_EQ(threads, kept);
  }
  for (const auto& [given, error] : std::vector<std::pair<std::string, std::string>>{
           {"0", "Value 0 not in range 1 to 4096"},
           {"4097", "Value 4097 not in range 1 to 4096"},
           {"Auto", "\"Auto\" is not an integer or auto"},
           {"+2", "\"+2\" is not an integer or auto"},
           {"-1", "Value -1 not in range 1 to 4096"}}) {
    CLI::App app("A daemon.", "daemon");
    Configure(app);
    std::string threads;
    app.add_option("--threads", threads, "threads")->check(InRangeOr(1, 4096, "auto"));
    Captured captured;
    const char* argv[] = {"daemon", "--threads", given.c_str()};
    EXPECT_EQ(Parse(app, 3, argv), kExitUsage) << given;
    EXPECT_EQ(captured.err.str(), "daemon: --threads: " + error + " (see 'daemon --help')\n");
  }
}

}  // namespace
}  // namespace mural::flags
