// `mural plan ...`: check, fmt, merge, stats and hash over MuRAL-PL files.
#ifndef MURAL_CLI_PLAN_COMMANDS_H_
#define MURAL_CLI_PLAN_COMMANDS_H_

#include "cli/command.h"

namespace mural::cli {

void AddPlanCommand(CLI::App& root);

}  // namespace mural::cli

#endif  // MURAL_CLI_PLAN_COMMANDS_H_
