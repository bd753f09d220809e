// `mural spec check SPEC`: can the spec's start satisfy its plan's first step? Per role, the
// first step's conditions on the ground truth at kick-off and what its player sees while
// looking around (worker::CheckStart). `mural run` and `mural job submit` run the same check
// and refuse a spec that cannot start, unless told --skip-start-check.
//
//   if (int code = RefuseUnstartable(e, path, "mural run"); code != kExitOk) return code;
#ifndef MURAL_CLI_SPEC_COMMANDS_H_
#define MURAL_CLI_SPEC_COMMANDS_H_

#include <string>

#include "cli/command.h"
#include "experiment/spec.h"

namespace mural::cli {

void AddSpecCommand(CLI::App& root);

// kExitOk when the spec can start; otherwise prints the check's report and why to stderr,
// prefixed by `command`, and returns kExitFailure.
int RefuseUnstartable(const experiment::Experiment& e, const std::string& spec_path,
                      const std::string& command);

}  // namespace mural::cli

#endif  // MURAL_CLI_SPEC_COMMANDS_H_
