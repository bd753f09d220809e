// The small argument layer of the `mural` command: each (sub)command declares its flags and
// positional arguments, and gets --help, one-line errors for unknown flags and exit code 2
// for usage errors, the same everywhere.
#ifndef MURAL_CLI_COMMAND_H_
#define MURAL_CLI_COMMAND_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace mural::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the command ran and found a problem
inline constexpr int kExitUsage = 2;    // bad flags, missing files

struct Flag {
  std::string name{};   // "--in-place"
  std::string alias{};  // "-o", or empty
  bool takes_value = false;
  std::string help{};
};

// Flags and positionals after parsing.
struct Args {
  std::map<std::string, std::string> values;  // flag name -> value ("" for booleans)
  std::vector<std::string> positional;
  bool Has(const std::string& flag) const { return values.count(flag) > 0; }
  // A reference into `values` (empty for an absent flag): `strtol(Get(f).c_str(), &end)`
  // keeps `end` valid, where a returned copy died at the end of the expression (ASan:
  // stack-use-after-scope in `mural run --threads`).
  const std::string& Get(const std::string& flag) const {
    static const std::string* const kNone = new std::string();
    auto it = values.find(flag);
    return it == values.end() ? *kNone : it->second;
  }
};

struct Command {
  std::string name{};     // "check"
  std::string summary{};  // one line for the parent's --help
  std::string usage{};    // "FILE..."
  std::vector<Flag> flags{};
  int min_positional = 0;
  int max_positional = -1;                // -1: unbounded
  std::function<int(const Args&)> run{};  // leaf commands
  std::vector<Command> subcommands{};     // groups
};

// Runs `command` on argv[first..]. `path` is the command's full name for messages.
int Dispatch(const Command& command, const std::string& path, int argc, char** argv, int first);

// "HOST:PORT" with PORT in 1..65534 (a Soccer Server's player port; the trainer is PORT+1).
bool ParseServerAddress(const std::string& text, std::string* host, int* port);

// The exit code for an input that was refused: a file that cannot be read (missing,
// unreadable, a directory, a FIFO or device, too large: base/read_file.h's errors) is a usage
// error, kExitUsage; an input that reads but does not parse or validate (kInvalidArgument) is
// the command's finding, kExitFailure.
int ExitCodeFor(const absl::Status& s);

// Writes `text` to `path` ("-": stdout) through a temporary file in the same directory and
// a rename, so a reader never sees half a file.
absl::Status WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace mural::cli

#endif  // MURAL_CLI_COMMAND_H_
