#include "cli/command.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace mural::cli {
namespace {

void PrintHelp(const Command& c, const std::string& path) {
  std::cout << "Usage: " << path;
  if (!c.subcommands.empty()) {
    std::cout << " COMMAND [ARGS...]\n\n" << c.summary << "\n\nCommands:\n";
    for (const Command& sub : c.subcommands) {
      std::cout << absl::StrFormat("  %-10s %s\n", sub.name, sub.summary);
    }
    std::cout << absl::StrFormat("\nRun '%s COMMAND --help' for a command's options.\n", path);
    return;
  }
  if (!c.flags.empty()) std::cout << " [OPTIONS]";
  if (!c.usage.empty()) std::cout << " " << c.usage;
  std::cout << "\n\n" << c.summary << "\n\nOptions:\n";
  for (const Flag& f : c.flags) {
    std::string names = f.alias.empty() ? f.name : absl::StrCat(f.alias, ", ", f.name);
    if (f.takes_value) absl::StrAppend(&names, " VALUE");
    std::cout << absl::StrFormat("  %-22s %s\n", names, f.help);
  }
  std::cout << absl::StrFormat("  %-22s %s\n", "-h, --help", "show this help");
}

int UsageError(const std::string& path, const std::string& message) {
  std::cerr << path << ": " << message << " (see '" << path << " --help')\n";
  return kExitUsage;
}

}  // namespace

int Dispatch(const Command& c, const std::string& path, int argc, char** argv, int first) {
  if (!c.subcommands.empty()) {
    if (first >= argc) return UsageError(path, "missing command");
    const std::string word = argv[first];
    if (word == "--help" || word == "-h" || word == "help") {
      PrintHelp(c, path);
      return kExitOk;
    }
    for (const Command& sub : c.subcommands) {
      if (sub.name == word)
        return Dispatch(sub, absl::StrCat(path, " ", word), argc, argv, first + 1);
    }
    if (absl::StartsWith(word, "-")) return UsageError(path, absl::StrCat("unknown flag ", word));
    return UsageError(path, absl::StrCat("unknown command '", word, "'"));
  }

  Args args;
  bool only_positional = false;
  for (int i = first; i < argc; ++i) {
    const std::string word = argv[i];
    if (only_positional || word == "-" || !absl::StartsWith(word, "-")) {
      args.positional.push_back(word);
      continue;
    }
    if (word == "--") {
      only_positional = true;
      continue;
    }
    if (word == "--help" || word == "-h") {
      PrintHelp(c, path);
      return kExitOk;
    }
    std::string name = word, value;
    bool has_inline_value = false;
    if (size_t eq = word.find('='); absl::StartsWith(word, "--") && eq != std::string::npos) {
      name = word.substr(0, eq);
      value = word.substr(eq + 1);
      has_inline_value = true;
    }
    const Flag* flag = nullptr;
    for (const Flag& f : c.flags) {
      if (f.name == name || (!f.alias.empty() && f.alias == name)) flag = &f;
    }
    if (!flag) return UsageError(path, absl::StrCat("unknown flag ", name));
    if (flag->takes_value && !has_inline_value) {
      if (i + 1 >= argc) return UsageError(path, absl::StrCat(flag->name, " needs a value"));
      value = argv[++i];
    } else if (!flag->takes_value && has_inline_value) {
      return UsageError(path, absl::StrCat(flag->name, " takes no value"));
    }
    args.values[flag->name] = value;
  }
  const int n = static_cast<int>(args.positional.size());
  if (n < c.min_positional) {
    return UsageError(path, absl::StrCat("missing ", c.usage.empty() ? "arguments" : c.usage));
  }
  if (c.max_positional >= 0 && n > c.max_positional) {
    return UsageError(
        path, absl::StrCat("unexpected argument '", args.positional[c.max_positional], "'"));
  }
  return c.run(args);
}

bool ParseServerAddress(const std::string& text, std::string* host, int* port) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  char* end = nullptr;
  const long p = std::strtol(text.c_str() + colon + 1, &end, 10);
  if (!end || *end != '\0' || end == text.c_str() + colon + 1 || p < 1 || p > 65534) return false;
  *host = text.substr(0, colon);
  *port = static_cast<int>(p);
  return true;
}

int ExitCodeFor(const absl::Status& s) {
  return s.code() == absl::StatusCode::kInvalidArgument ? kExitFailure : kExitUsage;
}

absl::Status WriteFileAtomically(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    return std::cout ? absl::OkStatus() : absl::DataLossError("stdout: write failed");
  }
  const std::string tmp = absl::StrCat(path, ".tmp.", ::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return absl::PermissionDeniedError(absl::StrCat(path, ": cannot write"));
    out << text;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      return absl::DataLossError(absl::StrCat(path, ": write failed"));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    return absl::PermissionDeniedError(absl::StrCat(path, ": ", ec.message()));
  }
  return absl::OkStatus();
}

}  // namespace mural::cli
