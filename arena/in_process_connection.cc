#include "arena/in_process_connection.h"

#include <cstddef>
#include <optional>
#include <string>
#include <variant>

#include "agent/world/world_model.h"
#include "base/status_macros.h"

namespace mural::arena {
namespace {

class InProcessConnection : public agent::ServerConnection {
 public:
  InProcessConnection(sim::World* world, int id) : world_(world), id_(id) {
    const sim::PlayerState& s = world->player(id);
    init_.side = s.side;
    init_.unum = s.unum;
    init_.play_mode = sim::PlayModeName(world->play_mode());
  }

  absl::StatusOr<std::vector<protocol::ServerMessage>> Receive() override {
    std::vector<protocol::ServerMessage> messages = world_->TakeMessages(id_);
    // A server sends every player_type message once, after init; the in-process player
    // gets its own type's just before the change that gives it that type, so that
    // trials pay for no types they do not use.
    const std::vector<sim::PlayerType>& types = world_->player_types();
    for (size_t i = 0; i < messages.size(); ++i) {
      const auto* p = std::get_if<protocol::ServerParamText>(&messages[i]);
      if (!p) continue;
      const std::optional<agent::PlayerTypeChange> c = agent::ParseChangePlayerTypeText(p->text);
      if (!c || c->unum != init_.unum || !c->type || *c->type < 0 ||
          *c->type >= static_cast<int>(types.size())) {
        continue;
      }
      messages.insert(messages.begin() + static_cast<std::ptrdiff_t>(i),
                      protocol::ServerMessage(protocol::ServerParamText{
                          sim::PlayerTypeText(types[*c->type], world_->params())}));
      ++i;
    }
    return messages;
  }

  absl::Status Send(const std::vector<protocol::PlayerCommand>& commands) override {
    for (const protocol::PlayerCommand& c : commands) {
      MURAL_RETURN_IF_ERROR(world_->Command(id_, c));
    }
    return absl::OkStatus();
  }

  const protocol::InitReply& init() const override { return init_; }

 private:
  sim::World* world_;
  int id_;
  protocol::InitReply init_;
};

}  // namespace

std::unique_ptr<agent::ServerConnection> ConnectInProcess(sim::World* world, int player_id) {
  return std::make_unique<InProcessConnection>(world, player_id);
}

}  // namespace mural::arena
