// `mural run`: a whole experiment (§3.6) in one process, on a pool of threads.
#ifndef MURAL_CLI_RUN_COMMAND_H_
#define MURAL_CLI_RUN_COMMAND_H_

#include "cli/command.h"

namespace mural::cli {

void AddRunCommand(CLI::App& root);

}  // namespace mural::cli

#endif  // MURAL_CLI_RUN_COMMAND_H_
