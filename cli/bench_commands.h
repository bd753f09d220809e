// `mural bench ...`: end-to-end measurements (today: the agents' skills).
#ifndef MURAL_CLI_BENCH_COMMANDS_H_
#define MURAL_CLI_BENCH_COMMANDS_H_

#include "cli/command.h"

namespace mural::cli {

void AddBenchCommand(CLI::App& root);

}  // namespace mural::cli

#endif  // MURAL_CLI_BENCH_COMMANDS_H_
