#include "base/flags_help.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "absl/flags/reflection.h"
#include "absl/flags/usage.h"
#include "absl/strings/match.h"
#include "absl/strings/str_replace.h"

namespace mural {

void ExitOnHelp(int argc, char** argv) {
  bool asked = false;
  for (int i = 1; i < argc; ++i) {
    asked |= std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0;
  }
  if (!asked) return;
  struct Row {
    std::string name, help, value;
  };
  std::vector<Row> rows;
  for (const auto& [name, flag] : absl::GetAllFlags()) {
    if (absl::StrContains(flag->Filename(), "absl/")) continue;  // Abseil's own
    rows.push_back(
        {absl::StrReplaceAll(std::string(name), {{"_", "-"}}), flag->Help(), flag->DefaultValue()});
  }
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.name < b.name; });
  std::cout << argv[0] << ": " << absl::ProgramUsageMessage() << "\n\nFlags:\n";
  for (const Row& r : rows) {
    std::cout << "  --" << r.name << "  " << r.help << " (default: \"" << r.value << "\")\n";
  }
  std::exit(0);
}

}  // namespace mural
