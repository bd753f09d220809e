// `--help` for the daemons: the usage line and every flag of the program (dashed, with its
// default and help), then exit 0. Abseil's own --help lists only flags defined in a file
// named like the program, which for mural-coordinator (main.cc) is none: it printed "No
// flags matched" and exited 1.
//
//   mural::ExitOnHelp(argc, argv);   // before absl::ParseCommandLine
#ifndef MURAL_BASE_FLAGS_HELP_H_
#define MURAL_BASE_FLAGS_HELP_H_

namespace mural {

// Prints the help and exits 0 when an argument is --help or -h; returns otherwise.
void ExitOnHelp(int argc, char** argv);

}  // namespace mural

#endif  // MURAL_BASE_FLAGS_HELP_H_
