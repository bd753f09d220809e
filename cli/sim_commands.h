// `mural sim ...`: the simulator's tools (trace replay; the UDP server).
#ifndef MURAL_CLI_SIM_COMMANDS_H_
#define MURAL_CLI_SIM_COMMANDS_H_

#include "cli/command.h"

namespace mural::cli {

void AddSimCommand(CLI::App& root);

}  // namespace mural::cli

#endif  // MURAL_CLI_SIM_COMMANDS_H_
