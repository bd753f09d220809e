// What the commands of `mural` share: the exit codes and the flag layer of base/flags.h
// (CLI11), the flags several commands take (--scale, --server, --mode), and how an input
// that was refused becomes an exit code.
//
//   CLI::App* run = root.add_subcommand("run", "Run a whole experiment ...");
//   auto flags = std::make_shared<RunFlags>();
//   AddScaleFlag(*run, flags->scale);
//   flags::OnRun(*run, [flags] { return Run(*flags); });
#ifndef MURAL_CLI_COMMAND_H_
#define MURAL_CLI_COMMAND_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "base/flags.h"
#include "experiment/states.h"
#include "google/protobuf/message.h"

namespace mural::cli {

using flags::kExitFailure;
using flags::kExitOk;
using flags::kExitUsage;

// --scale F: multiplies a spec's trial counts, by experiment::ParseScale's rule (a number
// in (0, 100]) that `mural run` and `mural job submit` share; `scale` keeps its value when
// the flag is not given.
CLI::Option* AddScaleFlag(CLI::App& command, double& scale, const std::string& help);

// A Soccer Server's address: HOST and its player port (the trainer is PORT+1).
struct ServerAddress {
  std::string text;  // as given: "127.0.0.1:6000"
  std::string host;
  int port = 0;
};

// --server HOST:PORT with PORT in 1..65534; `server` stays empty when not given.
CLI::Option* AddServerFlag(CLI::App& command, std::optional<ServerAddress>& server,
                           const std::string& help);

// --mode: train | retrieval | rl | search (experiment/states.h's names); `phase` keeps its
// value when the flag is not given.
CLI::Option* AddModeFlag(CLI::App& command, experiment::Phase& phase, const std::string& help);

// The exit code for an input that was refused: a file that cannot be read (missing,
// unreadable, a directory, a FIFO or device, too large: base/read_file.h's errors) is a usage
// error, kExitUsage; an input that reads but does not parse or validate (kInvalidArgument) is
// the command's finding, kExitFailure.
int ExitCodeFor(const absl::Status& s);

// Writes `text` to `path` ("-": stdout) through a temporary file in the same directory and
// a rename, so a reader never sees half a file.
absl::Status WriteFileAtomically(const std::string& path, const std::string& text);

// `message` in protobuf's JSON mapping as `--json` prints it: field names as in the proto,
// zero values printed; on lines with one-space indents (`multiline`) or on one line.
// Errors: protobuf's (an Any of an unknown type; none of our messages holds one).
absl::StatusOr<std::string> MessageJson(const google::protobuf::Message& message, bool multiline);

}  // namespace mural::cli

#endif  // MURAL_CLI_COMMAND_H_
