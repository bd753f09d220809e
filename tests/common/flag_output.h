// What our binaries' flag layer (base/flags.h) prints, read by tests: the rows of a
// `--help`'s "Flags:" list (to check that every flag has help text), and the one-line
// usage error.
//
//   "Flags:\n"
//   "  -h,--help                   show this help\n"
//   "  --max-trials-per-phase INT:1..\n"
//   "                              a job's trials of one phase ... (default: 10000000)\n"
#ifndef MURAL_TESTS_COMMON_FLAG_OUTPUT_H_
#define MURAL_TESTS_COMMON_FLAG_OUTPUT_H_

#include <algorithm>
#include <map>
#include <sstream>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/strip.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/run_bounded.h"

namespace mural::testing {

// Each flag of the "Flags:" list (its names and type, "--threads INT:1..256") -> its help
// text, continuation lines joined with a space ("" for a flag without help).
inline std::map<std::string, std::string> FlagRows(const std::string& help) {
  std::map<std::string, std::string> rows;
  std::istringstream in(help);
  std::string line, last;
  bool in_flags = false;
  while (std::getline(in, line)) {
    if (line == "Flags:") {
      in_flags = true;
      continue;
    }
    if (!in_flags) continue;
    if (line.empty()) break;
    if (absl::StartsWith(line, "  -")) {
      // Two spaces or more between the names and the text.
      const std::string row = line.substr(2);
      const size_t gap = row.find("  ");
      last = std::string(absl::StripAsciiWhitespace(row.substr(0, gap)));
      rows[last] =
          gap == std::string::npos ? "" : std::string(absl::StripAsciiWhitespace(row.substr(gap)));
    } else if (!last.empty()) {
      std::string& text = rows[last];
      if (!text.empty()) text += " ";
      text += std::string(absl::StripAsciiWhitespace(line));
    }
  }
  return rows;
}

// `r` was refused as a usage error of `command` ("mural trial", "mural-worker"): exit 2,
// nothing on stdout, and one line on stderr that starts with `what` after the command.
// `context` (the command line) is printed with a failure.
inline void ExpectUsageError(const Exited& r, const std::string& command, const std::string& what,
                             const std::string& context) {
  EXPECT_EQ(r.code, 2) << context << ": " << r.err;
  EXPECT_THAT(r.err, ::testing::StartsWith(command + ": " + what)) << context;
  EXPECT_THAT(r.err, ::testing::EndsWith(" (see '" + command + " --help')\n")) << context;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << context << ": " << r.err;
  EXPECT_EQ(r.out, "") << context;
}

}  // namespace mural::testing

#endif  // MURAL_TESTS_COMMON_FLAG_OUTPUT_H_
