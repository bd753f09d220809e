#include "cli/command.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "absl/strings/str_cat.h"
#include "base/quote.h"
#include "experiment/spec.h"
#include "google/protobuf/util/json_util.h"

namespace mural::cli {
namespace {

// "HOST:PORT" with PORT in 1..65534 (a Soccer Server's player port; the trainer is PORT+1).
std::optional<ServerAddress> ParseServerAddress(const std::string& text) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  const std::optional<int> port = flags::ParseInteger<int>(text.substr(colon + 1));
  if (!port || *port < 1 || *port > 65534) return std::nullopt;
  return ServerAddress{text, text.substr(0, colon), *port};
}

}  // namespace

CLI::Option* AddScaleFlag(CLI::App& command, double& scale, const std::string& help) {
  const CLI::Validator rule(
      [](std::string& text) -> std::string {
        if (experiment::ParseScale(text).ok()) return "";
        return absl::StrCat(QuoteInput(text), " is not a number in (0, 100]");
      },
      "(0, 100]");
  return command
      .add_option_function<std::string>(
          "--scale", [&scale](const std::string& text) { scale = *experiment::ParseScale(text); },
          help)
      ->check(rule)
      ->type_name("FLOAT")
      ->default_str(absl::StrCat(scale));
}

CLI::Option* AddServerFlag(CLI::App& command, std::optional<ServerAddress>& server,
                           const std::string& help) {
  const CLI::Validator rule(
      [](std::string& text) -> std::string {
        if (ParseServerAddress(text)) return "";
        return absl::StrCat(QuoteInput(text), " is not HOST:PORT with PORT in 1..65534");
      },
      "");
  return command
      .add_option_function<std::string>(
          "--server", [&server](const std::string& text) { server = ParseServerAddress(text); },
          help)
      ->check(rule)
      ->type_name("HOST:PORT");
}

CLI::Option* AddModeFlag(CLI::App& command, experiment::Phase& phase, const std::string& help) {
  using experiment::Phase;
  std::vector<std::pair<std::string, Phase>> modes;
  for (const Phase p :
       {Phase::PHASE_TRAIN, Phase::PHASE_RETRIEVAL, Phase::PHASE_RL, Phase::PHASE_SEARCH}) {
    modes.emplace_back(experiment::PhaseName(p), p);
  }
  return flags::AddChoice(command, "--mode", phase, std::move(modes), "MODE", help);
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

absl::StatusOr<std::string> MessageJson(const google::protobuf::Message& message, bool multiline) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = multiline;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, options);
  if (!status.ok()) return absl::InternalError(std::string(status.message()));
  return json;
}

}  // namespace mural::cli
