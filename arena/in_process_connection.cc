#include "arena/in_process_connection.h"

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
    return world_->TakeMessages(id_);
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
