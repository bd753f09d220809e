#include "agent/trainer.h"

#include <optional>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "agent/udp_socket.h"
#include "base/status_macros.h"
#include "sim/protocol/codec.h"
#include "sim/protocol/commands.h"

namespace mural::agent {

TrainerClient::~TrainerClient() = default;

absl::StatusOr<std::unique_ptr<TrainerClient>> TrainerClient::Connect(const std::string& host,
                                                                      int port, int version,
                                                                      int timeout_ms) {
  MURAL_ASSIGN_OR_RETURN(std::unique_ptr<UdpSocket> socket, UdpSocket::Open(host, port));
  std::unique_ptr<TrainerClient> t(new TrainerClient(std::move(socket), timeout_ms));
  MURAL_RETURN_IF_ERROR(t->SendText(absl::StrCat("(init (version ", version, "))")));
  while (true) {
    MURAL_ASSIGN_OR_RETURN(const std::string text, t->ReceiveText());
    if (text == "(init ok)") break;
    if (text.rfind("(error", 0) == 0) return absl::FailedPreconditionError(text);
  }
  // The server_param that follows says how the server's cycles end (rcssserver's always
  // lists synch_mode; one without it is taken to be in synch mode, as before we asked).
  while (true) {
    MURAL_ASSIGN_OR_RETURN(const std::string text, t->ReceiveText());
    std::optional<protocol::ParamMessage> param = protocol::ParseParamMessage(text);
    if (!param || param->head != "server_param") continue;
    if (auto v = param->fields.find("synch_mode"); v != param->fields.end()) {
      t->synch_mode_ = v->second == "1" || v->second == "true";
    }
    break;
  }
  // player_param comes next, with the number of player types; a server that sends none
  // leaves the next reply to the first command's Send, which skips parameters anyway.
  absl::StatusOr<std::string> text = t->socket_->Receive(t->timeout_ms_);
  std::optional<protocol::ParamMessage> player_param =
      text.ok() ? protocol::ParseParamMessage(*text) : std::nullopt;
  if (player_param && player_param->head == "player_param") {
    const std::optional<double> n = player_param->Number("player_types");
    if (n && *n >= 1) t->player_types_ = static_cast<int>(*n);
    // Then one player_type line per type.
    for (int i = 0; i < t->player_types_; ++i) {
      absl::StatusOr<std::string> line = t->socket_->Receive(t->timeout_ms_);
      if (!line.ok()) break;
      if (std::optional<PlayerType> type = ParsePlayerTypeText(*line)) t->types_[type->id] = *type;
    }
  }
  return t;
}

absl::Status TrainerClient::SendText(const std::string& text) { return socket_->Send(text); }

absl::StatusOr<std::string> TrainerClient::ReceiveText() { return socket_->Receive(timeout_ms_); }

std::vector<std::string> TrainerClient::CommandNames(absl::string_view text) {
  std::vector<std::string> names;
  int depth = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '(') {
      if (depth++ == 0) {
        size_t end = i + 1;
        while (end < text.size() && text[end] != ' ' && text[end] != '(' && text[end] != ')') {
          ++end;
        }
        names.emplace_back(text.substr(i + 1, end - i - 1));
      }
    } else if (text[i] == ')' && depth > 0) {
      --depth;
    }
  }
  return names;
}

absl::StatusOr<protocol::ServerMessage> TrainerClient::Send(const std::string& command) {
  // A command the server would not understand is refused before it is sent.
  MURAL_RETURN_IF_ERROR(protocol::ParseTrainerCommands(command).status());
  MURAL_RETURN_IF_ERROR(SendText(command));
  // One reply per command but (done), in order. (ok NAME ...) answers NAME: an (ok ...) of
  // another command is a late reply to an earlier one (it timed out) and is skipped; errors
  // and warnings name no command and answer the oldest one waiting, but for the warning
  // about a datagram without its NUL, which answers nothing (we never send one).
  std::optional<protocol::ServerMessage> last;
  for (const std::string& name : CommandNames(command)) {
    if (name == "done") continue;
    while (true) {
      MURAL_ASSIGN_OR_RETURN(const std::string text, ReceiveText());
      absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(text);
      if (!m.ok()) continue;
      if (const auto* v = std::get_if<protocol::GlobalView>(&*m); v && v->look) {
        if (name != "look") continue;
        last = *std::move(m);
        break;
      }
      const auto* r = std::get_if<protocol::Reply>(&*m);
      if (r == nullptr) continue;  // see_global with the eye on, parameters, hear
      if (r->kind == protocol::Reply::Kind::kError) {
        return absl::InvalidArgumentError(absl::StrCat("server: ", r->text));
      }
      if (r->kind == protocol::Reply::Kind::kWarning) {
        if (r->text == "message_not_null_terminated") continue;
        return absl::FailedPreconditionError(absl::StrCat("server warning: ", r->text));
      }
      // (ok NAME ...): the reply's text starts with the command's name.
      if (absl::string_view(r->text).substr(0, r->text.find(' ')) != name) continue;
      last = *std::move(m);
      break;
    }
  }
  if (!last) return absl::InvalidArgumentError("no trainer command that the server answers");
  return *std::move(last);
}

// Moves are written by the codec, whose numbers are the shortest text that reads back as the
// same double: StrCat's six digits would place a UDP trial's ball and players a few
// micrometres away from the same trial's in-process ones, and the trials would part.
absl::Status TrainerClient::MoveBall(double x, double y, double vx, double vy) {
  return Send(protocol::FormatTrainerCommand(protocol::MoveBall(x, y, vx, vy))).status();
}

absl::Status TrainerClient::MovePlayer(const std::string& team, int unum, double x, double y,
                                       double body_deg, double vx, double vy) {
  return Send(protocol::FormatTrainerCommand(
                  protocol::MovePlayer(team, unum, x, y, body_deg, vx, vy)))
      .status();
}

absl::Status TrainerClient::ChangeMode(const std::string& mode) {
  return Send(absl::StrCat("(change_mode ", mode, ")")).status();
}

absl::Status TrainerClient::ChangePlayerType(const std::string& team, int unum, int type) {
  return Send(protocol::FormatTrainerCommand(protocol::ChangePlayerType(team, unum, type)))
      .status();
}

absl::Status TrainerClient::Recover() { return Send("(recover)").status(); }

absl::StatusOr<protocol::GlobalView> TrainerClient::Look() {
  MURAL_ASSIGN_OR_RETURN(const protocol::ServerMessage m, Send("(look)"));
  const auto* v = std::get_if<protocol::GlobalView>(&m);
  if (!v) return absl::UnavailableError("look: no (ok look ...) reply");
  return *v;
}

}  // namespace mural::agent
