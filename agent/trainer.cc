#include "agent/trainer.h"

#include <optional>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "agent/udp_socket.h"
#include "base/status_macros.h"
#include "sim/protocol/codec.h"
#include "sim/protocol/commands.h"

namespace mural::agent {

// The trainer leaves with (bye): our server forgets it at once; rcssserver's offline coach
// has no such command and answers (error unknown_command) to the port this closes, and the
// refused datagram makes it drop the trainer (RemoteClient::recv's ECONNREFUSED), so that
// the next trainer is not told already_have_offline_coach.
TrainerClient::~TrainerClient() {
  if (socket_) (void)SendText("(bye)");
}

absl::StatusOr<std::unique_ptr<TrainerClient>> TrainerClient::Connect(const std::string& host,
                                                                      int port, int version,
                                                                      int timeout_ms) {
  std::unique_ptr<TrainerClient> t;
  // A server has one trainer at a time. One that just said (bye) to rcssserver is dropped
  // within a cycle or two of the server's (its loop reads the trainer port once per cycle,
  // and in synch mode before kick-off a cycle lasts 50 ms or more): its successor asks
  // again for up to a second before it gives up with the server's reason.
  for (int attempt = 0;; ++attempt) {
    MURAL_ASSIGN_OR_RETURN(std::unique_ptr<UdpSocket> socket, UdpSocket::Open(host, port));
    t.reset(new TrainerClient(std::move(socket), timeout_ms));
    MURAL_RETURN_IF_ERROR(t->SendText(absl::StrCat("(init (version ", version, "))")));
    std::string refused;
    while (true) {
      MURAL_ASSIGN_OR_RETURN(const std::string text, t->ReceiveText());
      if (text == "(init ok)") break;
      if (text.rfind("(error", 0) == 0) {
        refused = text;
        break;
      }
    }
    if (refused.empty()) break;
    t->socket_.reset();  // no (bye): this client never joined
    if (refused.find("already_have_offline_coach") == std::string::npos || attempt >= 20) {
      return absl::FailedPreconditionError(absl::StrCat("the trainer port refused: ", refused));
    }
    absl::SleepFor(absl::Milliseconds(50));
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
  for (absl::string_view command : CommandTexts(text)) {
    size_t end = 1;
    while (end < command.size() && command[end] != ' ' && command[end] != '(' &&
           command[end] != ')') {
      ++end;
    }
    names.emplace_back(command.substr(1, end - 1));
  }
  return names;
}

std::vector<absl::string_view> TrainerClient::CommandTexts(absl::string_view text) {
  std::vector<absl::string_view> out;
  int depth = 0;
  size_t start = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '(') {
      if (depth++ == 0) start = i;
    } else if (text[i] == ')' && depth > 0) {
      if (--depth == 0) out.push_back(text.substr(start, i + 1 - start));
    }
  }
  return out;
}

absl::StatusOr<protocol::ServerMessage> TrainerClient::Send(const std::string& command) {
  // A command the server would not understand is refused before it is sent.
  MURAL_RETURN_IF_ERROR(protocol::ParseTrainerCommands(command).status());
  // One command per datagram: rcssserver's trainer port executes only the first command of
  // a datagram (Coach::parse_command reads one) and ignores the rest, unanswered.
  std::optional<protocol::ServerMessage> last;
  for (absl::string_view text : CommandTexts(command)) {
    const std::string name = CommandNames(text).front();
    MURAL_RETURN_IF_ERROR(SendText(std::string(text)));
    if (name == "done") continue;  // (done) gets no reply
    MURAL_ASSIGN_OR_RETURN(last, AwaitReply(name));
  }
  if (!last) return absl::InvalidArgumentError("no trainer command that the server answers");
  return *std::move(last);
}

// The reply to the command `name` just sent. (ok NAME ...) answers NAME: an (ok ...) of
// another command is a late reply to an earlier one (it timed out) and is skipped; errors
// and warnings name no command and answer the oldest one waiting, but for the warning
// about a datagram without its NUL, which answers nothing (we never send one).
absl::StatusOr<protocol::ServerMessage> TrainerClient::AwaitReply(const std::string& name) {
  while (true) {
    MURAL_ASSIGN_OR_RETURN(const std::string text, ReceiveText());
    absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(text);
    if (!m.ok()) continue;
    if (const auto* v = std::get_if<protocol::GlobalView>(&*m); v && v->look) {
      if (name != "look") continue;
      return *std::move(m);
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
    return *std::move(m);
  }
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
