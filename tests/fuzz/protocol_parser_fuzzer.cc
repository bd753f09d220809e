// Fuzzes the Soccer Server protocol codec (sim/protocol/codec.h): no input may crash, hang
// or trip a sanitizer in any of the four parsers, and every see or sense_body that parses
// must format to a canonical text that parses back to the same message (format -> parse
// -> format is a fixed point).
//
// Seeds: tests/fuzz/corpus/protocol_parser/ (lines of the shared reference trace, commands,
// trainer commands and inits).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <variant>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/protocol/codec.h"
#include "sim/protocol/messages.h"

namespace {

using namespace mural::protocol;

void Require(bool ok, const char* what, const std::string& detail = "") {
  if (!ok) {
    std::fprintf(stderr, "invariant violated: %s\n%s\n", what, detail.c_str());
    std::abort();
  }
}

// `text` came from formatting a parsed message: it must parse to the same kind of message
// and format to itself again.
template <typename T>
void RequireFixedPoint(const std::string& text, int version) {
  absl::StatusOr<ServerMessage> again = ParseServerMessage(text);
  Require(again.ok(), "a formatted message parses", text);
  Require(std::holds_alternative<T>(*again), "a formatted message keeps its kind", text);
  const std::string twice = FormatServerMessage(*again, version);
  Require(twice == text, "format -> parse -> format is the identity",
          "first:  " + text + "\nsecond: " + twice);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);

  absl::StatusOr<ServerMessage> m = ParseServerMessage(text);
  if (m.ok()) {
    if (const auto* see = std::get_if<See>(&*m)) {
      RequireFixedPoint<See>(FormatSee(*see, 15), 15);
    } else if (const auto* sb = std::get_if<SenseBody>(&*m)) {
      // Version 19 prints every field; 7 the fewest.
      RequireFixedPoint<SenseBody>(FormatSenseBody(*sb, 19), 19);
      RequireFixedPoint<SenseBody>(FormatSenseBody(*sb, 7), 7);
    } else {
      (void)FormatServerMessage(*m, 15);
    }
  } else {
    Require(!m.status().message().empty(), "an error has a message");
  }

  absl::StatusOr<std::vector<PlayerCommand>> cmds = ParsePlayerCommands(text);
  if (cmds.ok()) {
    Require(!cmds->empty(), "an accepted datagram holds a command");
    for (const PlayerCommand& c : *cmds) (void)FormatPlayerCommand(c);
  } else {
    const std::string reason(cmds.status().message());
    Require(reason.rfind("illegal_command_form", 0) == 0 || reason.rfind("unknown_command", 0) == 0,
            "player command errors use the server's reasons", reason);
  }

  absl::StatusOr<ClientInit> init = ParseClientInit(text);
  (void)init;

  absl::StatusOr<std::vector<TrainerCommand>> trainer = ParseTrainerCommands(text);
  if (trainer.ok()) {
    for (const TrainerCommand& c : *trainer) (void)FormatTrainerCommand(c);
  }
  return 0;
}
