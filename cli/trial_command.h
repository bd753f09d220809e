// `mural trial`: one plan trial in the in-process simulator.
#ifndef MURAL_CLI_TRIAL_COMMAND_H_
#define MURAL_CLI_TRIAL_COMMAND_H_

#include "cli/command.h"

namespace mural::cli {

void AddTrialCommand(CLI::App& root);

}  // namespace mural::cli

#endif  // MURAL_CLI_TRIAL_COMMAND_H_
