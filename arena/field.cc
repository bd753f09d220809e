#include "arena/field.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <variant>

#include "absl/strings/str_cat.h"
#include "agent/trainer.h"
#include "agent/world/angles.h"
#include "arena/in_process_connection.h"
#include "base/status_macros.h"

namespace mural::arena {
namespace {

// The trainer's move clamps its angle to [-180, 180] (as the server bounds it), so a body of
// 270 must be sent as -90.
double NormalizedDeg(double deg) {
  deg = std::fmod(deg, 360);
  if (deg > 180) deg -= 360;
  if (deg <= -180) deg += 360;
  return deg;
}

// Off the pitch, spread out, so parked players neither collide nor block.
Vec2 ParkingSpot(const std::string& team, int unum, const std::string& first_team) {
  const double y = team == first_team ? -38.5 : 38.5;
  return Vec2(-50 + 4.0 * unum, y);
}

// The in-process world answers a trainer command as the server would: (ok ...) or
// (error ...).
absl::Status StatusOfReply(const protocol::ServerMessage& reply) {
  const auto* r = std::get_if<protocol::Reply>(&reply);
  if (r && r->kind == protocol::Reply::Kind::kError) {
    return absl::InvalidArgumentError(absl::StrCat("server: ", r->text));
  }
  return absl::OkStatus();
}

// The player pools of both fields: per team, in the order they connected. The first team
// to connect parks on one side of the pitch, the other on the other.
class PooledField : public Field {
 public:
  absl::StatusOr<Player> GetPlayer(const std::string& team, int index) final {
    std::vector<Entry>& pool = pools_[team];
    while (static_cast<int>(pool.size()) <= index) {
      MURAL_ASSIGN_OR_RETURN(Entry e, Connect(team));
      if (first_team_.empty()) first_team_ = team;
      pool.push_back(std::move(e));
    }
    const Entry& e = pool[index];
    return Player{e.connection.get(), team, e.unum};
  }

  absl::Status ParkAll() final {
    for (auto& [team, pool] : pools_) {
      for (const Entry& e : pool) {
        MURAL_RETURN_IF_ERROR(MovePlayer(team, e.unum, ParkingSpot(team, e.unum, first_team_), 0));
      }
    }
    return absl::OkStatus();
  }

 protected:
  struct Entry {
    int id;  // the world's player id (in-process; -1 over UDP)
    int unum;
    std::unique_ptr<agent::ServerConnection> connection;
  };
  // A new player of `team`.
  virtual absl::StatusOr<Entry> Connect(const std::string& team) = 0;

  // Synch mode over UDP: when every pooled player has answered a cycle whose step none has
  // read yet, waits for that step (agent::ServerConnection::AwaitStep). Mid-cycle, when some
  // player has yet to answer, there is nothing to wait for.
  absl::Status AwaitStepOfAnsweredCycle() {
    agent::ServerConnection* first = nullptr;
    for (const auto& [team, pool] : pools_) {
      for (const Entry& e : pool) {
        if (!e.connection->AwaitsStep()) return absl::OkStatus();
        if (!first) first = e.connection.get();
      }
    }
    return first ? first->AwaitStep() : absl::OkStatus();
  }

  // `idle` for each pooled player not in `active`, in pool order; its first error ends it.
  absl::Status ForEachIdle(const std::vector<agent::ServerConnection*>& active,
                           const std::function<absl::Status(const Entry&)>& idle) {
    for (auto& [team, pool] : pools_) {
      for (const Entry& e : pool) {
        if (std::find(active.begin(), active.end(), e.connection.get()) != active.end()) continue;
        MURAL_RETURN_IF_ERROR(idle(e));
      }
    }
    return absl::OkStatus();
  }

 private:
  std::map<std::string, std::vector<Entry>> pools_;
  std::string first_team_;
};

class InProcess : public PooledField {
 public:
  InProcess(uint64_t seed, const sim::ServerParams& params) : world_(params, seed) {}

  absl::Status MovePlayer(const std::string& team, int unum, const Vec2& pos,
                          double body_deg) override {
    return StatusOfReply(
        world_.Trainer(sim::MovePlayer(team, unum, pos.x(), pos.y(), NormalizedDeg(body_deg))));
  }
  absl::Status MoveBall(const Vec2& pos, const Vec2& vel) override {
    return StatusOfReply(world_.Trainer(sim::MoveBall(pos.x(), pos.y(), vel.x(), vel.y())));
  }
  absl::Status ChangePlayerType(const std::string& team, int unum, int type) override {
    return StatusOfReply(world_.Trainer(sim::ChangePlayerType(team, unum, type)));
  }
  int player_types() const override { return static_cast<int>(world_.player_types().size()); }
  double KickableArea(int type) const override {
    const std::vector<sim::PlayerType>& types = world_.player_types();
    const sim::PlayerType& t = types[type >= 0 && type < static_cast<int>(types.size()) ? type : 0];
    return t.player_size + world_.params().ball_size + t.kickable_margin;
  }
  absl::Status PlayOn() override {
    return StatusOfReply(world_.Trainer(sim::ChangeMode("play_on")));
  }
  absl::Status FinishCycle(const std::vector<agent::ServerConnection*>& active) override {
    // Idle players' queues are drained so that they do not grow.
    MURAL_RETURN_IF_ERROR(ForEachIdle(active, [&](const Entry& e) {
      world_.TakeMessages(e.id);
      return absl::OkStatus();
    }));
    world_.Step();
    return absl::OkStatus();
  }
  absl::StatusOr<Truth> Look() override {
    Truth t;
    t.time = world_.time();
    t.ball_pos = world_.ball().pos;
    t.ball_vel = world_.ball().vel;
    for (size_t i = 0; i < world_.num_players(); ++i) {
      const sim::PlayerState& s = world_.player(static_cast<int>(i));
      t.players[{s.team, s.unum}] = {s.pos, s.body};
    }
    return t;
  }
  sim::World* world() override { return &world_; }

 private:
  absl::StatusOr<Entry> Connect(const std::string& team) override {
    MURAL_ASSIGN_OR_RETURN(const int id, world_.Connect(team, false, 15));
    return Entry{id, world_.player(id).unum, ConnectInProcess(&world_, id)};
  }

  sim::World world_;
};

class Udp : public PooledField {
 public:
  Udp(std::string host, int port, std::unique_ptr<agent::TrainerClient> trainer)
      : host_(std::move(host)),
        port_(port),
        trainer_(std::move(trainer)),
        real_time_(!trainer_->synch_mode()) {}

  bool real_time() const override { return real_time_; }

  absl::Status MovePlayer(const std::string& team, int unum, const Vec2& pos,
                          double body_deg) override {
    MURAL_RETURN_IF_ERROR(AwaitStep());
    return trainer_->MovePlayer(team, unum, pos.x(), pos.y(), NormalizedDeg(body_deg));
  }
  absl::Status MoveBall(const Vec2& pos, const Vec2& vel) override {
    MURAL_RETURN_IF_ERROR(AwaitStep());
    return trainer_->MoveBall(pos.x(), pos.y(), vel.x(), vel.y());
  }
  absl::Status ChangePlayerType(const std::string& team, int unum, int type) override {
    MURAL_RETURN_IF_ERROR(AwaitStep());
    return trainer_->ChangePlayerType(team, unum, type);
  }
  int player_types() const override { return trainer_->player_types(); }
  double KickableArea(int type) const override {
    auto it = trainer_->types().find(type);
    const agent::PlayerType t = it == trainer_->types().end() ? agent::PlayerType() : it->second;
    return t.player_size + sim::ServerParams().ball_size + t.kickable_margin;
  }
  absl::Status PlayOn() override {
    MURAL_RETURN_IF_ERROR(AwaitStep());
    // Two commands, each answered before the next (rcssserver executes one per datagram).
    // In synch mode rcssserver reads them only once it has sent the kick-off cycle's
    // (think); when (ok change_mode) is here, so is each player's (hear 0 referee play_on),
    // and the players' Receive, which reads what came after the (think) too, hears it in
    // the kick-off cycle (Trial counts a cycle missed when they did not).
    MURAL_RETURN_IF_ERROR(trainer_->Recover());
    return trainer_->ChangeMode("play_on");
  }
  absl::Status FinishCycle(const std::vector<agent::ServerConnection*>& active) override {
    if (real_time_) {
      // The server's clock runs on; idle players only drop what came for them.
      return ForEachIdle(active, [](const Entry& e) {
        e.connection->DropPending();
        return absl::OkStatus();
      });
    }
    // Synch mode waits for every connected player: idle ones read their cycle and answer.
    // What an idle player hears does not matter; that it answers does.
    return ForEachIdle(active, [](const Entry& e) {
      MURAL_RETURN_IF_ERROR(e.connection->Receive().status());
      return e.connection->Send({});
    });
  }
  absl::StatusOr<Truth> Look() override {
    Truth t;
    MURAL_ASSIGN_OR_RETURN(const protocol::GlobalView v, trainer_->Look());
    t.time = v.time;
    for (const protocol::GlobalObject& o : v.objects) {
      if (o.kind == protocol::GlobalObject::Kind::kBall) {
        t.ball_pos = Vec2(o.x, o.y);
        t.ball_vel = Vec2(o.vx, o.vy);
      } else if (o.kind == protocol::GlobalObject::Kind::kPlayer) {
        t.players[{o.team, o.unum}] = {Vec2(o.x, o.y), agent::Rad(o.body)};
      }
    }
    return t;
  }

 private:
  absl::StatusOr<Entry> Connect(const std::string& team) override {
    MURAL_ASSIGN_OR_RETURN(std::unique_ptr<agent::ServerConnection> c,
                           agent::ConnectUdp(host_, port_, team, false, 15, 5000,
                                             real_time_ ? agent::ServerTiming::kRealTime
                                                        : agent::ServerTiming::kSynch));
    const int unum = c->init().unum;
    return Entry{-1, unum, std::move(c)};
  }

  // Synch mode: a trainer command between cycles must reach the server after the step of
  // the cycle every player just answered, not race the last (done). Looks need no wait:
  // they are taken during a cycle.
  absl::Status AwaitStep() { return real_time_ ? absl::OkStatus() : AwaitStepOfAnsweredCycle(); }

  std::string host_;
  int port_;
  std::unique_ptr<agent::TrainerClient> trainer_;
  const bool real_time_;  // the server said synch_mode 0
};

}  // namespace

std::unique_ptr<Field> InProcessField(uint64_t seed, const sim::ServerParams& params) {
  return std::make_unique<InProcess>(seed, params);
}

absl::StatusOr<std::unique_ptr<Field>> UdpField(const std::string& host, int port) {
  MURAL_ASSIGN_OR_RETURN(std::unique_ptr<agent::TrainerClient> trainer,
                         agent::TrainerClient::Connect(host, port + 1));
  return std::unique_ptr<Field>(new Udp(host, port, std::move(trainer)));
}

}  // namespace mural::arena
