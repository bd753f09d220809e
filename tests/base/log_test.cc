// base/log.h: the --log-level flag (its six names, its help, its refusals) and the lines the
// logger Init sets up writes to stderr.
#include "base/log.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "base/flags.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/run_bounded.h"

namespace mural::log {
namespace {

using ::testing::HasSubstr;
using Level = spdlog::level::level_enum;

TEST(LevelNameTest, NamesTheLevelsAsTheFlagTakesThem) {
  EXPECT_EQ(LevelName(Level::trace), "trace");
  EXPECT_EQ(LevelName(Level::debug), "debug");
  EXPECT_EQ(LevelName(Level::info), "info");
  EXPECT_EQ(LevelName(Level::warn), "warn");
  EXPECT_EQ(LevelName(Level::err), "error");
  EXPECT_EQ(LevelName(Level::off), "off");
  EXPECT_EQ(LevelName(Level::critical), "critical");  // not a flag value: nothing logs at it
}

// What the program writes to its stderr (file descriptor 2) while alive.
class StderrFile {
 public:
  StderrFile() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, 2);
    ::close(fd);
  }
  StderrFile(const StderrFile&) = delete;
  StderrFile& operator=(const StderrFile&) = delete;
  ~StderrFile() {
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
  }
  std::string Text() {
    std::fflush(stderr);
    return testing::ReadFile(path_);
  }

 private:
  testing::ScratchDir dir_;
  const std::string path_ = dir_.path() + "/stderr";
  int saved_ = -1;
};

// `daemon ARGS...` parsed by an app with only --log-level: the exit code (-1: go on), the
// level, and what was said on stderr.
struct Parsed {
  int code = -1;
  Level level = Level::info;
  std::string err;
};

Parsed ParseFlags(std::vector<const char*> args) {
  CLI::App app("A daemon.", "daemon");
  flags::Configure(app);
  Parsed p;
  AddLevelFlag(app, p.level);
  args.insert(args.begin(), "daemon");
  std::stringstream captured;
  std::streambuf* cerr = std::cerr.rdbuf(captured.rdbuf());
  p.code = flags::Parse(app, static_cast<int>(args.size()), args.data()).value_or(-1);
  std::cerr.rdbuf(cerr);
  p.err = captured.str();
  return p;
}

TEST(LevelFlagTest, TakesEachOfTheSixNamesAndDefaultsToInfo) {
  const std::vector<std::pair<const char*, Level>> names = {
      {"trace", Level::trace}, {"debug", Level::debug}, {"info", Level::info},
      {"warn", Level::warn},   {"error", Level::err},   {"off", Level::off}};
  for (const auto& [name, level] : names) {
    const Parsed p = ParseFlags({"--log-level", name});
    EXPECT_EQ(p.code, -1) << name << ": " << p.err;
    EXPECT_EQ(p.level, level) << name;
    EXPECT_EQ(ParseFlags({absl::StrCat("--log-level=", name).c_str()}).level, level) << name;
  }
  EXPECT_EQ(ParseFlags({}).level, Level::info);
  EXPECT_EQ(ParseFlags({"--log-level", "debug", "--log-level", "error"}).level, Level::err);
}

TEST(LevelFlagTest, RefusesAnyOtherWordNamingTheSix) {
  for (const char* bad : {"loud", "WARN", "warning", "critical", "err", "2", "info "}) {
    const Parsed p = ParseFlags({"--log-level", bad});
    EXPECT_EQ(p.code, flags::kExitUsage) << bad;
    EXPECT_EQ(p.err,
              absl::StrCat("daemon: --log-level: ", bad,
                           " not in {trace,debug,info,warn,error,off} (see 'daemon --help')\n"));
  }
  const Parsed missing = ParseFlags({"--log-level"});
  EXPECT_EQ(missing.code, flags::kExitUsage);
  EXPECT_THAT(missing.err, HasSubstr("daemon: --log-level: "));
}

TEST(LevelFlagTest, HelpShowsTheNamesAndTheDefault) {
  for (const Level level : {Level::info, Level::debug}) {
    CLI::App app("A daemon.", "daemon");
    flags::Configure(app);
    Level value = level;
    AddLevelFlag(app, value);
    const std::string help = app.help();
    EXPECT_THAT(help, HasSubstr("--log-level LEVEL:{trace,debug,info,warn,error,off}")) << help;
    EXPECT_THAT(help, HasSubstr(absl::StrCat("(default: ", LevelName(level), ")"))) << help;
  }
}

// The logger's lines, split; the lines' common start ("TIME NAME[PID] ") checked and cut.
std::vector<std::string> Lines(const std::string& text, const std::string& program) {
  const std::regex start(R"(^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}[+-]\d\d:\d\d )" + program +
                         R"(\[)" + std::to_string(::getpid()) + R"(\] )");
  std::vector<std::string> lines;
  for (absl::string_view line : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    std::smatch m;
    const std::string l(line);
    EXPECT_TRUE(std::regex_search(l, m, start)) << l;
    lines.push_back(m.suffix());
  }
  return lines;
}

TEST(InitTest, WritesOneLinePerEventAtTheLevelAndAboveWithTimeProgramAndPid) {
  StderrFile err;
  Init("test-daemon", Level::debug);
  spdlog::trace("not shown");
  spdlog::debug("a debug line {}", 1);
  spdlog::info("an info line");
  spdlog::warn("a warning");
  spdlog::error("a status message: {}", absl::string_view("from Abseil"));
  EXPECT_THAT(Lines(err.Text(), "test-daemon"),
              ::testing::ElementsAre("debug: a debug line 1", "info: an info line",
                                     "warn: a warning", "error: a status message: from Abseil"));
}

TEST(InitTest, WarnHidesInfoAndOffHidesEverything) {
  StderrFile err;
  Init("test-daemon", Level::warn);
  spdlog::info("an info line");
  spdlog::debug("a debug line");
  spdlog::warn("a warning");
  EXPECT_THAT(Lines(err.Text(), "test-daemon"), ::testing::ElementsAre("warn: a warning"));
  Init("other", Level::off);
  spdlog::error("an error");
  EXPECT_THAT(Lines(err.Text(), "test-daemon"), ::testing::ElementsAre("warn: a warning"));
}

}  // namespace
}  // namespace mural::log
