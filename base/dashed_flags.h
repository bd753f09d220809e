// The daemons' flags are spelled with dashes (--user-token-file), as every other command of
// the project; Abseil flag names cannot hold '-'. Call before absl::ParseCommandLine.
#ifndef MURAL_BASE_DASHED_FLAGS_H_
#define MURAL_BASE_DASHED_FLAGS_H_

#include <cstring>

namespace mural {

inline void DashesToUnderscores(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--", 2) != 0) continue;
    for (char* c = argv[i] + 2; *c && *c != '='; ++c) {
      if (*c == '-') *c = '_';
    }
  }
}

}  // namespace mural

#endif  // MURAL_BASE_DASHED_FLAGS_H_
