// `mural cluster up`: the embedded default cluster on this machine.
#ifndef MURAL_CLI_CLUSTER_COMMAND_H_
#define MURAL_CLI_CLUSTER_COMMAND_H_

#include <string>

#include "cli/command.h"

namespace mural::cli {

void AddClusterCommand(CLI::App& root);

// The state directory: --state-dir, else $XDG_STATE_HOME/mural, else ~/.local/state/mural.
std::string StateDir(const std::string& flag);

}  // namespace mural::cli

#endif  // MURAL_CLI_CLUSTER_COMMAND_H_
