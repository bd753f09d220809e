// `mural agent` (one player over UDP) and `mural trainer` (trainer commands over UDP).
#ifndef MURAL_CLI_AGENT_COMMANDS_H_
#define MURAL_CLI_AGENT_COMMANDS_H_

#include "cli/command.h"

namespace mural::cli {

void AddAgentCommand(CLI::App& root);
void AddTrainerCommand(CLI::App& root);

}  // namespace mural::cli

#endif  // MURAL_CLI_AGENT_COMMANDS_H_
