// The command line of every binary of the project (`mural`, `mural-coordinator`,
// `mural-worker`): CLI11 apps with one help layout, one strict reading of integers and one
// exit contract, so that the three behave alike.
//
//   CLI::App app("a MuRAL Cluster worker", "mural-worker");
//   mural::flags::Configure(app);
//   int threads = 0;
//   mural::flags::AddInteger(app, "--threads", threads, "trial threads")
//       ->check(mural::flags::InRange(1, 4096));
//   if (std::optional<int> code = mural::flags::Parse(app, argc, argv)) return *code;
//
// Exit codes: kExitOk, kExitFailure (the program ran and found a problem), kExitUsage. A
// usage error (an unknown flag or command, a bad or missing value, a missing argument)
// prints one line on stderr that names what is wrong and where to look:
//   mural run: --threads: Value 0 not in range 1 to 256 (see 'mural run --help')
// --help or -h, at any level, prints that level's usage, flags (each with its help, range
// and default) and commands on stdout, and exits 0. In a group of commands, `help` does
// the same (`mural plan help`).
#ifndef MURAL_BASE_FLAGS_H_
#define MURAL_BASE_FLAGS_H_

#include <charconv>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "CLI/CLI.hpp"

namespace mural::flags {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the program ran and found a problem
inline constexpr int kExitUsage = 2;    // bad flags, missing arguments, unreadable inputs

// Gives `app` the project's conventions. Call it before adding options or subcommands,
// which inherit them: -h/--help, the help layout ("Usage:" first, then the description,
// "Arguments:", "Flags:", "Commands:"), a flag given a value (--json=1) refused, the last
// value of a flag given twice.
void Configure(CLI::App& app);

// Makes `app` a group: it holds commands, one of which must be named (else "missing
// command"); `help`, added here after the others, prints the group's help. Call it once the
// group's commands are added.
void Group(CLI::App& app);

// What `command` does when the command line chooses it; the action's return is the exit
// code of Run. The action runs after every flag was read and checked.
void OnRun(CLI::App& command, std::function<int()> action);

// Parses argv[1..] with `app` and runs the chosen command's action. Returns its exit code;
// kExitOk after --help or when the command has no action; kExitUsage after a usage error.
int Run(CLI::App& app, int argc, const char* const* argv);

// Parses argv[1..] with `app`: std::nullopt when the flags are good and the program should
// go on; else the exit code to end with now (--help: kExitOk; a usage error: kExitUsage),
// the help or the error already printed. For programs without actions (the daemons).
std::optional<int> Parse(CLI::App& app, int argc, const char* const* argv);

// A usage error found after parsing (flags that are fine alone but not together): prints
// the one-line error for `command` and returns kExitUsage.
int UsageError(const CLI::App& command, const std::string& message);

// `text` as a T written in decimal: digits, with a '-' in front for a negative value of a
// signed T; nothing else (no '+', spaces, hex, octal, exponent). std::nullopt when it is
// not one, or does not fit T. CLI11's own conversion reads with strtoll(..., 0), so it takes
// " 1", "+1", "0x10" and "010" (8), and for unsigned types "-1" (the largest value).
template <typename T>
std::optional<T> ParseInteger(std::string_view text) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  T value{};
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, ec] = std::from_chars(first, last, value, 10);
  if (text.empty() || ec != std::errc() || end != last) return std::nullopt;
  return value;
}

// Why `text` is no T for ParseInteger (quoted with base/quote.h): "\"x\" is not an integer",
// "... is not a non-negative integer", "... is out of range".
std::string IntegerError(const std::string& text, bool is_signed);

// A validator that lets through only what ParseInteger<T> reads, rewritten in canonical
// decimal ("007" -> "7") so that CLI11's conversion and its range checks read that value.
template <typename T>
CLI::Validator Integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::optional<T> v = ParseInteger<T>(text);
        if (!v) return IntegerError(text, std::is_signed_v<T>);
        text = std::to_string(*v);
        return "";
      },
      "");
}

// An integer flag (or positional argument) read by Integer<T>, with its default shown in
// the help when `show_default`.
template <typename T>
CLI::Option* AddInteger(CLI::App& app, const std::string& name, T& value, const std::string& help,
                        bool show_default = false) {
  CLI::Option* option = app.add_option(name, value, help)->transform(Integer<T>());
  if (show_default) option->capture_default_str();
  return option;
}

// The same for a flag that may be absent (std::nullopt then).
template <typename T>
CLI::Option* AddInteger(CLI::App& app, const std::string& name, std::optional<T>& value,
                        const std::string& help) {
  return app.add_option(name, value, help)->transform(Integer<T>());
}

// A flag that takes one of the names of `choices` and stores its value, so the program
// sees a typed value and never an unchecked string. The help shows the names after `type`
// and the default, the name of `value`'s value when added ("--mode MODE:{train,rl}",
// "(default: train)"); any other word is a usage error that lists them all:
//   mural trial: --mode: fly not in {train,retrieval,rl,search} (see 'mural trial --help')
template <typename T>
CLI::Option* AddChoice(CLI::App& app, const std::string& name, T& value,
                       std::vector<std::pair<std::string, T>> choices, const std::string& type,
                       const std::string& help) {
  std::vector<std::string> names;
  std::string default_name;
  for (const auto& [n, v] : choices) {
    names.push_back(n);
    if (v == value) default_name = n;
  }
  return app
      .add_option_function<std::string>(
          name,
          [&value, choices = std::move(choices)](const std::string& text) {
            for (const auto& [n, v] : choices) {
              if (n == text) value = v;
            }
          },
          help)
      ->check(CLI::IsMember(names))
      ->type_name(type)
      ->default_str(default_name);
}

// CLI::Range(lo, hi), described as "lo..hi" in the help (CLI11 says "INT in [lo - hi]").
template <typename T>
CLI::Validator InRange(T lo, T hi) {
  CLI::Validator range = CLI::Range(lo, hi);
  range.description(std::to_string(lo) + ".." + std::to_string(hi));
  return range;
}

// An integer in [lo, hi], or `word` as it is (`--threads auto`), described as
// "lo..hi|word". For a flag read into a string with check(): the text is kept as given
// ("007" too), so the program reads the integer with ParseInteger<T>.
template <typename T>
CLI::Validator InRangeOr(T lo, T hi, const std::string& word) {
  return CLI::Validator(
      [lo, hi, word](std::string& text) -> std::string {
        if (text == word) return "";
        const std::optional<T> v = ParseInteger<T>(text);
        if (!v) return IntegerError(text, std::is_signed_v<T>) + " or " + word;
        if (*v < lo || *v > hi) {
          return "Value " + std::to_string(*v) + " not in range " + std::to_string(lo) + " to " +
                 std::to_string(hi);
        }
        return "";
      },
      std::to_string(lo) + ".." + std::to_string(hi) + "|" + word);
}

// HOST:PORT (a port in 0..65535, a host, [IPv6] in brackets), or `word` as it is
// (`--http-listen off`). Not described in the help: the flag's type name says HOST:PORT.
CLI::Validator HostPortOr(const std::string& word);

// At least `lo`, described as "lo.." (CLI::Range up to the largest T would print that
// number in every error). For a flag read by Integer<T>.
template <typename T>
CLI::Validator AtLeast(T lo) {
  return CLI::Validator(
      [lo](std::string& text) -> std::string {
        const std::optional<T> v = ParseInteger<T>(text);
        if (!v) return IntegerError(text, std::is_signed_v<T>);
        return *v < lo ? "Value " + text + " is less than " + std::to_string(lo) : "";
      },
      std::to_string(lo) + "..");
}

}  // namespace mural::flags

#endif  // MURAL_BASE_FLAGS_H_
