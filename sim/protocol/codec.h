// Text form of the protocol messages in messages.h, in the formats of the Soccer Server
// for client protocol versions 7 to 19 (short names from 7; sense_body fields by version as
// the facts sheet's table gives them).
//
//   std::string text = FormatSee(see, /*version=*/15);    // "(see 3 ((f c) 9.4 0 ...) ...)"
//   absl::StatusOr<ServerMessage> m = ParseServerMessage(text);  // back to the struct
//
//   absl::StatusOr<std::vector<PlayerCommand>> cmds = ParsePlayerCommands("(dash 100)(turn 30)");
//
// Parsing never crashes on bad input: it returns kInvalidArgument with the reason the
// server would give (illegal_command_form, unknown_command). Thread-safe.
#ifndef MURAL_SIM_PROTOCOL_CODEC_H_
#define MURAL_SIM_PROTOCOL_CODEC_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/protocol/messages.h"

namespace mural::protocol {

// The server prints doubles like a default C++ stream (6 significant digits, %g), so
// -0 prints as "-0".
std::string FormatNumber(double v);
void AppendNumber(double v, std::string* out);

std::string FormatSee(const See& see, int version);
std::string FormatSenseBody(const SenseBody& sb, int version);
std::string FormatGlobalView(const GlobalView& view);
std::string FormatHear(const Hear& hear);
std::string FormatInitReply(const InitReply& init);
std::string FormatReply(const Reply& reply);
std::string FormatServerMessage(const ServerMessage& m, int version);

absl::StatusOr<ServerMessage> ParseServerMessage(absl::string_view text);

// One datagram of player commands; the server accepts several in one message.
// Errors use the server's reasons: "unknown_command" or "illegal_command_form".
absl::StatusOr<std::vector<PlayerCommand>> ParsePlayerCommands(absl::string_view text);
std::string FormatPlayerCommand(const PlayerCommand& c);

// `(init ...)` / `(reconnect ...)` from a player, or `(init (version V))` from a trainer.
absl::StatusOr<ClientInit> ParseClientInit(absl::string_view text);

absl::StatusOr<std::vector<TrainerCommand>> ParseTrainerCommands(absl::string_view text);
std::string FormatTrainerCommand(const TrainerCommand& c);

// A parameter message, `(server_param (NAME VALUE)...)`, `(player_param ...)` or
// `(player_type (id N)(NAME VALUE)...)`: its head and each field's value as text (a quoted
// string unquoted). nullopt for text that is not one such list.
struct ParamMessage {
  std::string head;
  std::map<std::string, std::string> fields;
  // The field as a finite number, or nullopt when it is missing or not a number.
  std::optional<double> Number(const std::string& name) const;
};
std::optional<ParamMessage> ParseParamMessage(absl::string_view text);

absl::string_view ViewWidthName(ViewWidth w);
absl::string_view ViewQualityName(ViewQuality q);

}  // namespace mural::protocol

#endif  // MURAL_SIM_PROTOCOL_CODEC_H_
