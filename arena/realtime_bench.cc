#include "arena/realtime_bench.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <numbers>
#include <thread>
#include <variant>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "agent/connection.h"
#include "agent/skills/agenda.h"
#include "agent/skills/follow_ball.h"
#include "agent/trainer.h"
#include "base/status_macros.h"
#include "sim/udp_server.h"

namespace mural::arena {
namespace {

struct Player {
  std::string team;
  std::unique_ptr<agent::ServerConnection> connection;
  agent::WorldModel wm;
  agent::Agenda agenda;
  int64_t cycles = 0;
  int64_t missed_at_start = 0;
  absl::Status status;

  explicit Player(std::string t)
      : team(t), wm(Model(t)), agenda(std::make_unique<agent::FollowBall>(3.0, 1 << 30)) {}

  static agent::WorldModel::Options Model(const std::string& team) {
    agent::WorldModel::Options o;
    o.team = team;
    return o;
  }

  // One cycle: read it, follow the ball, answer.
  absl::Status Cycle() {
    MURAL_ASSIGN_OR_RETURN(const std::vector<protocol::ServerMessage> messages,
                           connection->Receive());
    for (const protocol::ServerMessage& m : messages) {
      wm.Update(m);
      cycles += std::holds_alternative<protocol::SenseBody>(m) ? 1 : 0;
    }
    std::vector<protocol::PlayerCommand> commands = agenda.Step(wm);
    wm.NoteSent(commands);
    return connection->Send(commands);
  }
};

// Our simulator's real-time server on free loopback ports, run on a thread of its own.
class LocalServer {
 public:
  static absl::StatusOr<std::unique_ptr<LocalServer>> Start(uint64_t seed) {
    sim::ServerOptions o;
    o.port = 0;
    o.seed = seed;
    MURAL_ASSIGN_OR_RETURN(std::unique_ptr<sim::UdpServer> server, sim::UdpServer::Start(o));
    return std::unique_ptr<LocalServer>(new LocalServer(std::move(server)));
  }
  ~LocalServer() {
    stop_ = true;
    thread_.join();
  }
  int port() const { return server_->player_port(); }

 private:
  explicit LocalServer(std::unique_ptr<sim::UdpServer> server) : server_(std::move(server)) {
    thread_ = std::thread([this] { (void)server_->Run(&stop_); });
  }
  std::unique_ptr<sim::UdpServer> server_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

absl::StatusOr<RealTimeFigures> RunRealTimeBench(const RealTimeBenchOptions& options) {
  if (options.players < 1 || options.players > 22 || options.cycles < 1) {
    return absl::InvalidArgumentError("1 to 22 players and at least one cycle");
  }
  std::unique_ptr<LocalServer> local;
  std::string host = options.host;
  int port = options.port;
  if (host.empty()) {
    MURAL_ASSIGN_OR_RETURN(local, LocalServer::Start(options.seed));
    host = "127.0.0.1";
    port = local->port();
  }
  MURAL_ASSIGN_OR_RETURN(std::unique_ptr<agent::TrainerClient> trainer,
                         agent::TrainerClient::Connect(host, port + 1));
  if (trainer->synch_mode()) {
    return absl::FailedPreconditionError(
        absl::StrCat(host, ":", port, " runs in synch mode; the bench needs real time"));
  }

  // Connected (and synchronized, about seven cycles each) in parallel.
  std::vector<std::unique_ptr<Player>> players;
  for (int i = 0; i < options.players; ++i) {
    players.push_back(std::make_unique<Player>(i % 2 == 0 ? "Left" : "Right"));
  }
  {
    std::vector<std::thread> connecting;
    for (std::unique_ptr<Player>& p : players) {
      connecting.emplace_back([&p, &host, port] {
        absl::StatusOr<std::unique_ptr<agent::ServerConnection>> c =
            agent::ConnectUdp(host, port, p->team, false, 15, 5000, agent::ServerTiming::kRealTime);
        if (c.ok()) {
          p->connection = *std::move(c);
          p->wm.Update(p->connection->init());
        } else {
          p->status = c.status();
        }
      });
    }
    for (std::thread& t : connecting) t.join();
  }
  for (const std::unique_ptr<Player>& p : players) MURAL_RETURN_IF_ERROR(p->status);

  // On a ring of 10 m around the ball, facing it, then play.
  MURAL_RETURN_IF_ERROR(trainer->MoveBall(0, 0));
  for (size_t i = 0; i < players.size(); ++i) {
    const double a = 2 * std::numbers::pi * static_cast<double>(i) / players.size();
    MURAL_RETURN_IF_ERROR(trainer->MovePlayer(players[i]->team, players[i]->connection->init().unum,
                                              10 * std::cos(a), 10 * std::sin(a),
                                              a * 180 / std::numbers::pi + 180));
  }
  MURAL_RETURN_IF_ERROR(trainer->ChangeMode("play_on"));
  for (std::unique_ptr<Player>& p : players) {
    p->connection->DropPending();  // the cycles spent connecting the others
    p->missed_at_start = p->connection->missed_cycles();
  }

  const absl::Time start = absl::Now();
  if (options.one_thread) {
    bool more = true;
    while (more) {
      more = false;
      for (std::unique_ptr<Player>& p : players) {
        if (p->cycles >= options.cycles) continue;
        MURAL_RETURN_IF_ERROR(p->Cycle());
        more = true;
      }
    }
  } else {
    std::vector<std::thread> threads;
    for (std::unique_ptr<Player>& p : players) {
      threads.emplace_back([&p, &options] {
        while (p->status.ok() && p->cycles < options.cycles) p->status = p->Cycle();
      });
    }
    for (std::thread& t : threads) t.join();
    for (const std::unique_ptr<Player>& p : players) MURAL_RETURN_IF_ERROR(p->status);
  }

  RealTimeFigures f;
  f.seconds = absl::ToDoubleSeconds(absl::Now() - start);
  int64_t read = 0;
  for (const std::unique_ptr<Player>& p : players) {
    const int64_t missed = p->connection->missed_cycles() - p->missed_at_start;
    f.missed.push_back(missed);
    f.cycles.push_back(p->cycles);
    f.missed_total += missed;
    f.missed_max = std::max(f.missed_max, missed);
    read += p->cycles;
  }
  f.missed_per_player_per_1000 = 1000.0 * static_cast<double>(f.missed_total) / read;
  return f;
}

}  // namespace mural::arena
