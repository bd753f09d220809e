#include "base/flags.h"

#include <algorithm>
#include <iostream>
#include <memory>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "base/quote.h"

namespace mural::flags {
namespace {

constexpr char kHelpCommand[] = "help";

constexpr size_t kHelpWidth = 100;  // the repository's line length

// `text` wrapped at kHelpWidth, its first line starting at column `at` (already written),
// every further line indented to `indent`.
std::string Wrap(const std::string& text, size_t at, size_t indent) {
  std::string out;
  size_t line = at;        // the columns used on the current line
  bool line_empty = true;  // no word on it yet (a word longer than the width stays whole)
  for (absl::string_view word : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    if (!line_empty && line + 1 + word.size() > kHelpWidth) {
      absl::StrAppend(&out, "\n", std::string(indent, ' '));
      line = indent;
      line_empty = true;
    }
    if (!line_empty) {
      out += ' ';
      ++line;
    }
    absl::StrAppend(&out, word);
    line += word.size();
    line_empty = false;
  }
  return out;
}

// One row of a help list: "  NAME" padded to `column`, then `text` wrapped with its
// continuation lines under its first (a NAME too long for the column gets a line of its own).
std::string HelpRow(const std::string& name, const std::string& text, size_t column) {
  std::string out = absl::StrCat("  ", name);
  if (text.empty()) return out + "\n";
  if (out.size() + 2 > column) {  // at least two spaces before the text
    absl::StrAppend(&out, "\n", std::string(column, ' '));
  } else {
    out.resize(column, ' ');
  }
  return absl::StrCat(out, Wrap(text, column, column), "\n");
}

// "Usage: PATH [FLAGS] ARGS" first, then the description, then arguments, flags and
// commands; a flag's range after its type ("INT:1..256"), its default after its help.
class HelpFormatter : public CLI::Formatter {
 public:
  HelpFormatter() {
    label("OPTIONS", "FLAGS");
    label("SUBCOMMAND", "COMMAND");
    label("SUBCOMMANDS", "COMMANDS");
    label("Positionals", "Arguments");
    column_width(30);
  }

  std::string make_help(const CLI::App* app, std::string name,
                        CLI::AppFormatMode mode) const override {
    if (mode == CLI::AppFormatMode::Sub) return make_expanded(app);
    std::string out = make_usage(app, name);
    if (!app->get_description().empty()) {
      absl::StrAppend(&out, "\n", Wrap(app->get_description(), 0, 0), "\n");
    }
    absl::StrAppend(&out, make_positionals(app), make_groups(app, mode),
                    make_subcommands(app, mode));
    if (!app->get_subcommands({}).empty()) {
      absl::StrAppend(&out, "\nRun '", name, " COMMAND --help' for a command's flags.\n");
    }
    return out;
  }

  std::string make_option_opts(const CLI::Option* opt) const override {
    if (opt->get_type_size() == 0 || opt->get_type_name().empty()) return "";
    return absl::StrCat(" ", opt->get_type_name());
  }

  std::string make_option_desc(const CLI::Option* opt) const override {
    std::string desc = opt->get_description();
    if (opt->get_required() && !opt->get_positional()) absl::StrAppend(&desc, " (required)");
    if (!opt->get_default_str().empty()) {
      absl::StrAppend(&desc, " (default: ", opt->get_default_str(), ")");
    }
    return desc;
  }

  // A positional's row names it as the usage line does ("FILE..."); a flag's gives its
  // names and type ("-o,--output OUT").
  std::string make_option(const CLI::Option* opt, bool is_positional) const override {
    std::string name = make_option_name(opt, is_positional);
    if (!is_positional) {
      name += make_option_opts(opt);
    } else if (opt->get_expected_max() >= CLI::detail::expected_max_vector_size) {
      name += "...";
    }
    return HelpRow(name, make_option_desc(opt), get_column_width());
  }

  std::string make_subcommand(const CLI::App* sub) const override {
    return HelpRow(sub->get_display_name(true), sub->get_description(), get_column_width());
  }
};

// CLI11 gives each subcommand its help flag before the option defaults it inherits (the
// group "Flags"): put them in that group, in the whole tree.
void GroupHelpWithFlags(CLI::App& app) {
  if (CLI::Option* help = app.get_help_ptr(); help != nullptr) help->group("Flags");
  for (CLI::App* sub : app.get_subcommands(std::function<bool(CLI::App*)>())) {
    GroupHelpWithFlags(*sub);
  }
}

// The commands the command line chose, outermost first (`app` itself, its chosen
// subcommand, that one's, ...).
std::vector<const CLI::App*> Chosen(const CLI::App& app) {
  std::vector<const CLI::App*> chain = {&app};
  while (true) {
    const std::vector<const CLI::App*> subs =
        chain.back()->get_subcommands([](const CLI::App* sub) { return sub->parsed(); });
    if (subs.empty()) return chain;
    chain.push_back(subs.front());
  }
}

// "mural plan check": the names from the outermost app down to `app`.
std::string PathOf(const CLI::App& app) {
  std::string path = app.get_name();
  for (const CLI::App* p = app.get_parent(); p != nullptr; p = p->get_parent()) {
    path = absl::StrCat(p->get_name(), " ", path);
  }
  return path;
}

bool IsGroup(const CLI::App& app) { return !app.get_subcommands({}).empty(); }

int PrintHelp(const std::vector<const CLI::App*>& chain) {
  const CLI::App* app = chain.back();
  if (app->get_name() == kHelpCommand && chain.size() > 1) app = chain[chain.size() - 2];
  std::cout << app->get_formatter()->make_help(app, PathOf(*app), CLI::AppFormatMode::Normal);
  std::cout.flush();
  return kExitOk;
}

// Words CLI11 could not place (an unknown flag, an unknown command of a group, one argument
// too many): said for the outermost command with such a word. false when there are none.
bool ReportExtras(const std::vector<const CLI::App*>& chain) {
  for (const CLI::App* app : chain) {
    const std::vector<std::string> extra = app->remaining(false);
    if (extra.empty()) continue;
    const std::string& word = extra.front();
    if (absl::StartsWith(word, "--")) {
      UsageError(*app, absl::StrCat("unknown flag ", word.substr(0, word.find('='))));
    } else if (word.size() > 1 && word[0] == '-') {
      UsageError(*app, absl::StrCat("unknown flag ", word));
    } else if (IsGroup(*app)) {
      UsageError(*app, absl::StrCat("unknown command '", word, "'"));
    } else {
      UsageError(*app, absl::StrCat("unexpected argument '", word, "'"));
    }
    return true;
  }
  return false;
}

// CLI11's message, with the flag it names spelt as on the command line where CLI11 drops
// the dashes ("json was given a disallowed flag override").
std::string Message(const CLI::ParseError& e) {
  const std::string what = e.what();
  constexpr absl::string_view kOverride = " was given a disallowed flag override";
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr &&
      absl::EndsWith(what, kOverride)) {
    const std::string name = what.substr(0, what.size() - kOverride.size());
    return absl::StrCat(name.size() > 1 ? "--" : "-", name, " takes no value");
  }
  return what;
}

bool HelpAsked(const std::vector<const CLI::App*>& chain) {
  return std::any_of(chain.begin(), chain.end(), [](const CLI::App* app) {
    return app->get_help_ptr() != nullptr && app->get_help_ptr()->count() > 0;
  });
}

// The exit code for an error CLI11 threw, having said what it needs to. --help wins over
// every error (CLI11 checks values first); words that fit nowhere are said before the
// rest, as they are what a user mistyped.
int Report(const CLI::App& app, const CLI::ParseError& e) {
  const std::vector<const CLI::App*> chain = Chosen(app);
  if (dynamic_cast<const CLI::Success*>(&e) != nullptr || HelpAsked(chain)) {
    return PrintHelp(chain);
  }
  if (dynamic_cast<const CLI::RuntimeError*>(&e) != nullptr) return e.get_exit_code();
  if (ReportExtras(chain)) return kExitUsage;
  const CLI::App& at = *chain.back();
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && IsGroup(at)) {
    return UsageError(at, "missing command");
  }
  return UsageError(at, Message(e));
}

}  // namespace

void Configure(CLI::App& app) {
  app.formatter(std::make_shared<HelpFormatter>());
  // A flag given twice takes its last value, as Abseil's flags and getopt do.
  app.option_defaults()->group("Flags")->disable_flag_override()->multi_option_policy(
      CLI::MultiOptionPolicy::TakeLast);
  app.set_help_flag("-h,--help", "show this help");
  app.group("Commands");
}

void Group(CLI::App& app) {
  app.require_subcommand(1);
  app.add_subcommand(kHelpCommand, "show this help")->callback([] { throw CLI::CallForHelp(); });
}

void OnRun(CLI::App& command, std::function<int()> action) {
  // CLI11's way out of a callback with an exit code: Run catches it.
  command.callback([action = std::move(action)] {
    if (const int code = action(); code != kExitOk) throw CLI::RuntimeError(code);
  });
}

std::optional<int> Parse(CLI::App& app, int argc, const char* const* argv) {
  GroupHelpWithFlags(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return Report(app, e);
  }
  return std::nullopt;
}

int Run(CLI::App& app, int argc, const char* const* argv) {
  return Parse(app, argc, argv).value_or(kExitOk);
}

int UsageError(const CLI::App& command, const std::string& message) {
  // One line, whatever the message quotes of the command line.
  std::string line;
  for (const char c : BoundedMessage(message)) {
    if (absl::ascii_iscntrl(c)) {
      absl::StrAppend(&line, absl::StrFormat("\\x%02x", static_cast<unsigned char>(c)));
    } else {
      line += c;
    }
  }
  const std::string path = PathOf(command);
  std::cerr << path << ": " << line << " (see '" << path << " --help')\n";
  return kExitUsage;
}

std::string IntegerError(const std::string& text, bool is_signed) {
  const bool negative = !text.empty() && text[0] == '-';
  const std::string_view digits = std::string_view(text).substr(negative ? 1 : 0);
  const bool decimal = !digits.empty() && std::all_of(digits.begin(), digits.end(),
                                                      [](char c) { return c >= '0' && c <= '9'; });
  if (decimal && negative && !is_signed) {
    return absl::StrCat(QuoteInput(text), " is not a non-negative integer");
  }
  if (decimal) return absl::StrCat(QuoteInput(text), " is out of range");
  return absl::StrCat(QuoteInput(text), " is not an integer");
}

CLI::Validator HostPortOr(const std::string& word) {
  return CLI::Validator(
      [word](std::string& text) -> std::string {
        if (text == word) return "";
        const size_t colon = text.rfind(':');
        const std::optional<int> port =
            colon == std::string::npos ? std::nullopt : ParseInteger<int>(text.substr(colon + 1));
        if (colon == std::string::npos || colon == 0 || !port || *port < 0 || *port > 65535) {
          return absl::StrCat(QuoteInput(text), " is not HOST:PORT (a port in 0..65535) or ", word);
        }
        return "";
      },
      "");
}

}  // namespace mural::flags
