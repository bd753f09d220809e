// The command line's --json writer is base/json.h (`mural::Json`, which `mural::cli` code
// names as `Json`). This header only forwards to it, for cli/trial_command.cc, which is being
// rewritten elsewhere; once that file includes base/json.h, delete this one.
#ifndef MURAL_CLI_JSON_H_
#define MURAL_CLI_JSON_H_

#include "base/json.h"

#endif  // MURAL_CLI_JSON_H_
