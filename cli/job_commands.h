// `mural job submit|list|status|watch|cancel|download|report` and `mural workers`: the
// coordinator's user API from the command line.
#ifndef MURAL_CLI_JOB_COMMANDS_H_
#define MURAL_CLI_JOB_COMMANDS_H_

#include "cli/command.h"

namespace mural::cli {

void AddJobCommand(CLI::App& root);
void AddWorkersCommand(CLI::App& root);  // `mural workers`

}  // namespace mural::cli

#endif  // MURAL_CLI_JOB_COMMANDS_H_
