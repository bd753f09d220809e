#include "sim/udp_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <optional>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/status_macros.h"
#include "sim/game_log.h"
#include "sim/protocol/codec.h"
#include "sim/world.h"

namespace mural::sim {
namespace {

using Clock = std::chrono::steady_clock;

absl::Status Errno(absl::string_view what) {
  return absl::InternalError(absl::StrCat(what, ": ", std::strerror(errno)));
}

// A non-blocking UDP socket bound to addr:port (0 = any free port).
absl::StatusOr<int> BindSocket(const std::string& addr, int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return Errno("socket");
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, addr.c_str(), &sa.sin_addr) != 1) {
    ::close(fd);
    return absl::InvalidArgumentError(absl::StrCat("not an IPv4 address: ", addr));
  }
  if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    absl::Status s = Errno(absl::StrCat("bind ", addr, ":", port));
    ::close(fd);
    return s;
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

int PortOf(int fd) {
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  return ntohs(sa.sin_port);
}

bool SameAddress(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

constexpr int kBeforeKickOffPauseMs = 50;

}  // namespace

struct UdpServer::Impl {
  struct Client {
    enum class Kind { kPlayer, kTrainer, kCoach };
    Kind kind = Kind::kPlayer;
    int fd = -1;  // dedicated socket
    sockaddr_in addr{};
    int version = 15;
    int world_id = -1;   // players
    bool asked = false;  // synch mode: sent this cycle's (think), so the step waits for it
    bool done = false;   // answered (done) this cycle
    bool eye = false;    // trainer / coach: see_global every cycle
    bool gone = false;
    // Synch mode: the player's commands of this cycle, executed at the step in client order.
    std::vector<protocol::PlayerCommand> pending;
  };

  ServerOptions options;
  World world;
  int player_fd = -1, trainer_fd = -1, coach_fd = -1;
  std::vector<Client> clients;
  // Synch mode: a cycle's (think) has gone out and the step waits for the (done)s. Cycles
  // run from the first player on, before kick-off too (the clock stands, nothing moves),
  // as in the Soccer Server: players look around before the trainer starts play.
  bool cycle_open = false;
  // Before kick-off the Soccer Server sleeps 50 ms per (think) (facts §7): the next think.
  Clock::time_point think_at{};
  int64_t cycles = 0;
  std::unique_ptr<GameLogWriter> log;
  absl::Status log_error;  // the first failed Append

  explicit Impl(const ServerOptions& o) : options(o), world(o.params, o.seed, World::Options()) {}

  ~Impl() {
    for (int fd : {player_fd, trainer_fd, coach_fd}) {
      if (fd >= 0) ::close(fd);
    }
    for (Client& c : clients) {
      if (c.fd >= 0) ::close(c.fd);
    }
  }

  void Send(const Client& c, const std::string& text) {
    // The server terminates every message with a NUL byte.
    std::string buf = text;
    buf.push_back('\0');
    ::sendto(c.fd, buf.data(), buf.size(), 0, reinterpret_cast<const sockaddr*>(&c.addr),
             sizeof c.addr);
  }
  void SendTo(int fd, const sockaddr_in& addr, const std::string& text) {
    std::string buf = text;
    buf.push_back('\0');
    ::sendto(fd, buf.data(), buf.size(), 0, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  }

  std::string ServerParamText() const {
    // synch_mode as run, so that a client can tell (agent::TrainerClient::synch_mode).
    ServerParams as_run = options.params;
    as_run.synch_mode = options.synch;
    as_run.port = PortOf(player_fd);  // the port it listens on, not the default 6000
    std::string out = "(server_param ";
    for (const auto& [name, v] : as_run.Values()) {
      absl::StrAppend(&out, "(", name, " ", protocol::FormatNumber(v), ")");
    }
    return out + ")";
  }

  std::string PlayerParamText() const {
    // As in the game log: every type may repeat and players keep type 0 until the trainer
    // changes it (game_log.cc, FormatPlayerParamLine).
    return FormatPlayerParamLine(options.seed, static_cast<int>(world.player_types().size()));
  }

  // server_param, player_param and every player type, as rcssserver sends them after init.
  void SendParams(const Client& c) {
    Send(c, ServerParamText());
    Send(c, PlayerParamText());
    for (const PlayerType& t : world.player_types()) Send(c, PlayerTypeText(t, options.params));
  }

  Client* FindByAddress(const sockaddr_in& from) {
    for (Client& c : clients) {
      if (!c.gone && SameAddress(c.addr, from)) return &c;
    }
    return nullptr;
  }

  absl::StatusOr<Client*> NewClient(Client::Kind kind, const sockaddr_in& from, int version) {
    MURAL_ASSIGN_OR_RETURN(const int fd, BindSocket(options.bind, 0));
    Client c;
    c.kind = kind;
    c.fd = fd;
    c.addr = from;
    c.version = version;
    clients.push_back(c);
    return &clients.back();
  }

  // A datagram on the public player port: init or reconnect.
  void OnPlayerPort(const sockaddr_in& from, const std::string& text) {
    absl::StatusOr<protocol::ClientInit> init = protocol::ParseClientInit(text);
    if (!init.ok() || init->team.empty()) {
      SendTo(player_fd, from,
             init.ok() ? "(error illegal_command_form)"
                       : absl::StrCat("(error ", ReasonOf(init.status()), ")"));
      return;
    }
    if (init->reconnect) {
      for (Client& c : clients) {
        if (c.kind != Client::Kind::kPlayer || c.world_id < 0) continue;
        const PlayerState& s = world.player(c.world_id);
        if (s.team == init->team && s.unum == init->unum) {
          c.addr = from;
          c.gone = false;
          protocol::InitReply r;
          r.reconnect = true;
          r.side = s.side;
          r.play_mode = PlayModeName(world.play_mode());
          Send(c, protocol::FormatInitReply(r));
          SendParams(c);
          return;
        }
      }
      SendTo(player_fd, from, "(error no_such_player)");
      return;
    }
    const int version = static_cast<int>(init->version);
    if (version < 7 || version > 19) {
      SendTo(player_fd, from, "(error no_more_player_or_goalie_or_illegal_client_version)");
      return;
    }
    absl::StatusOr<int> id = world.Connect(init->team, init->goalie, version);
    if (!id.ok()) {
      SendTo(player_fd, from, absl::StrCat("(error ", id.status().message(), ")"));
      return;
    }
    absl::StatusOr<Client*> c = NewClient(Client::Kind::kPlayer, from, version);
    if (!c.ok()) return;
    (*c)->world_id = *id;
    // A player that joins during a cycle owes its (done) from the next cycle on.
    const PlayerState& s = world.player(*id);
    protocol::InitReply r;
    r.side = s.side;
    r.unum = s.unum;
    r.play_mode = PlayModeName(world.play_mode());
    Send(**c, protocol::FormatInitReply(r));
    SendParams(**c);
    // Then, as rcssserver: the sense_body of the current cycle, and the first (think) only
    // after the before-kick-off pause (its synch loop steps, senses and sleeps 50 ms before
    // it asks; an external client counts sense_body 0).
    for (const protocol::ServerMessage& m : world.TakeMessages(*id)) {
      Send(**c, protocol::FormatServerMessage(m, version));
    }
    if (options.synch && !cycle_open) {
      think_at =
          std::max(think_at, Clock::now() + std::chrono::milliseconds(kBeforeKickOffPauseMs));
    }
  }

  static std::string ReasonOf(const absl::Status& s) {
    // Codec errors read "illegal_command_form: detail"; the reply carries the reason only.
    std::string m(s.message());
    return m.substr(0, m.find(':'));
  }

  void OnTrainerPort(const sockaddr_in& from, const std::string& text) {
    absl::StatusOr<protocol::ClientInit> init = protocol::ParseClientInit(text);
    if (init.ok() && init->team.empty() && !init->reconnect) {
      // One trainer at a time, as rcssserver (Stadium::parseCoachInit).
      for (const Client& other : clients) {
        if (other.kind == Client::Kind::kTrainer && !other.gone) {
          SendTo(trainer_fd, from, "(error already_have_offline_coach)");
          return;
        }
      }
      absl::StatusOr<Client*> c =
          NewClient(Client::Kind::kTrainer, from, static_cast<int>(init->version));
      if (!c.ok()) return;
      Send(**c, "(init ok)");
      SendParams(**c);
      return;
    }
    // A first message that is not init is executed anonymously, answered from the port.
    Client anonymous;
    anonymous.kind = Client::Kind::kTrainer;
    anonymous.fd = trainer_fd;
    anonymous.addr = from;
    OnTrainer(anonymous, text);
  }

  void OnCoachPort(const sockaddr_in& from, const std::string& text) {
    absl::StatusOr<protocol::ClientInit> init = protocol::ParseClientInit(text);
    if (!init.ok() || init->team.empty() || init->reconnect) {
      SendTo(coach_fd, from, "(error illegal_command_form)");
      return;
    }
    absl::StatusOr<Client*> c =
        NewClient(Client::Kind::kCoach, from, static_cast<int>(init->version));
    if (!c.ok()) return;
    Send(**c, "(init l ok)");
    SendParams(**c);
  }

  void OnPlayer(Client& c, const std::string& text) {
    absl::StatusOr<std::vector<protocol::PlayerCommand>> cmds = protocol::ParsePlayerCommands(text);
    if (!cmds.ok()) {
      Send(c, absl::StrCat("(error ", ReasonOf(cmds.status()), ")"));
      return;
    }
    for (const protocol::PlayerCommand& cmd : *cmds) {
      if (cmd.kind == protocol::PlayerCommand::Kind::kDone) {
        c.done = true;
      } else if (cmd.kind == protocol::PlayerCommand::Kind::kBye) {
        c.gone = true;
        return;
      } else if (options.synch) {
        // A turn or kick draws the simulator's noise when it is executed: executed as they
        // arrive, the players' commands drew it in whatever order the datagrams came, and
        // the same trial ended differently from run to run. In synch mode nothing is sensed
        // between a command and the step, so the step executes them in client order.
        c.pending.push_back(cmd);
      } else {
        Execute(c, cmd);
      }
    }
  }

  void Execute(Client& c, const protocol::PlayerCommand& cmd) {
    if (absl::Status s = world.Command(c.world_id, cmd); !s.ok()) {
      Send(c, absl::StrCat("(error ", s.message(), ")"));
    }
  }

  // Synch mode: the cycle's player commands, client after client, each in its own order.
  void ExecutePending() {
    for (Client& c : clients) {
      std::vector<protocol::PlayerCommand> cmds;
      cmds.swap(c.pending);
      if (c.gone) continue;
      for (const protocol::PlayerCommand& cmd : cmds) Execute(c, cmd);
    }
  }

  void OnTrainer(Client& c, const std::string& text) {
    // A trainer's (bye) leaves: rcssserver's offline coach has no such command, but drops
    // the trainer when its reply to one finds the trainer's port closed.
    if (c.fd != trainer_fd && text.rfind("(bye)", 0) == 0) {
      c.gone = true;
      return;
    }
    absl::StatusOr<std::vector<protocol::TrainerCommand>> cmds =
        protocol::ParseTrainerCommands(text);
    if (!cmds.ok()) {
      Send(c, absl::StrCat("(error ", ReasonOf(cmds.status()), ")"));
      return;
    }
    // Only a datagram's first command, as rcssserver's Coach::parse_command: the rest is
    // ignored, unanswered.
    if (cmds->size() > 1) cmds->resize(1);
    for (const protocol::TrainerCommand& cmd : *cmds) {
      using K = protocol::TrainerCommand::Kind;
      if (cmd.kind == K::kDone) {
        c.done = true;
        continue;
      }
      if (cmd.kind == K::kEye) c.eye = cmd.on;
      protocol::ServerMessage reply = world.Trainer(cmd);
      Send(c, protocol::FormatServerMessage(reply, c.version));
    }
    AnnouncePlayMode();
  }

  void OnCoach(Client& c, const std::string& text) {
    if (text.rfind("(done)", 0) == 0) {
      c.done = true;
    } else if (text.rfind("(look)", 0) == 0) {
      Send(c, protocol::FormatGlobalView(world.Look(true)));
    } else if (text.rfind("(eye on)", 0) == 0 || text.rfind("(eye off)", 0) == 0) {
      c.eye = text.rfind("(eye on)", 0) == 0;
      Send(c, c.eye ? "(ok eye on)" : "(ok eye off)");
    } else {
      Send(c, "(error unknown_command)");
    }
  }

  // Players hear the referee announce each new play mode at once: a trainer's change
  // leaves only the world's referee messages queued, and they go out now.
  void AnnouncePlayMode() {
    for (Client& c : clients) {
      if (c.kind != Client::Kind::kPlayer) continue;
      for (const protocol::ServerMessage& m : world.TakeMessages(c.world_id)) {
        if (!c.gone) Send(c, protocol::FormatServerMessage(m, c.version));
      }
    }
  }

  // Who is asked to think: every player, and a trainer or coach with its eye on.
  bool Thinks(const Client& c) const {
    if (c.gone) return false;
    if (c.kind == Client::Kind::kPlayer) return true;
    return c.eye;
  }

  bool HasPlayers() const {
    for (const Client& c : clients) {
      if (!c.gone && c.kind == Client::Kind::kPlayer) return true;
    }
    return false;
  }

  // Every client asked this cycle has answered; clients that came since wait for the next.
  bool AllDone() const {
    for (const Client& c : clients) {
      if (c.asked && !c.gone && !c.done) return false;
    }
    return true;
  }

  void SendThink() {
    if (!options.synch) return;
    cycle_open = false;  // with nobody to wait for, the clock waits for a player
    for (Client& c : clients) {
      c.asked = Thinks(c);
      if (!c.asked) continue;
      c.done = false;
      Send(c, "(think)");
      cycle_open = true;
    }
  }

  // Sends each player what the world queued for it; with `eyes`, the trainer and coaches
  // with their eye on get see_global too.
  void SendQueued(bool eyes) {
    for (Client& c : clients) {
      if (c.gone) continue;
      if (c.kind == Client::Kind::kPlayer) {
        for (const protocol::ServerMessage& m : world.TakeMessages(c.world_id)) {
          Send(c, protocol::FormatServerMessage(m, c.version));
        }
      } else if (c.eye && eyes) {
        Send(c, protocol::FormatGlobalView(world.Look(false)));
      }
    }
    // Disconnected players' queues must not grow.
    for (const Client& c : clients) {
      if (c.gone && c.kind == Client::Kind::kPlayer) world.TakeMessages(c.world_id);
    }
  }

  // Real time: one tick of rcssserver's StandardTimer, 10 ms, 30 to its 300 ms sequence
  // (IsStepTick, IsVisualTick); coaches' see_global after each step. Each player's see thus comes
  // at a fixed offset in its cycle that depends on when it connected and on its view mode (Appendix
  // C of the dissertation; agent/connection.cc synchronizes with it).
  void RealTimeTick() {
    tick = tick % 30 + 1;
    const bool step = IsStepTick(tick), visual = IsVisualTick(tick);
    if (step) {
      world.Advance();
      ++cycles;
      if (log && log_error.ok()) log_error = log->Append(world);
    }
    if (visual) world.VisualTick();
    if (step || visual) SendQueued(/*eyes=*/step);
  }

  void StepAndSend() {
    ExecutePending();
    world.Step();
    ++cycles;
    if (log && log_error.ok()) log_error = log->Append(world);
    SendQueued(/*eyes=*/true);
    if (options.synch && world.play_mode() == PlayMode::kBeforeKickOff) {
      cycle_open = false;  // the loop sends the next think after the pause
      think_at = Clock::now() + std::chrono::milliseconds(kBeforeKickOffPauseMs);
      return;
    }
    SendThink();
  }

  void Receive(int fd) {
    char buf[8192];
    while (true) {
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n =
          ::recvfrom(fd, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n < 0) return;  // EAGAIN: drained
      // Clients end each datagram with a NUL; one that does not is still executed, after a
      // warning to clients of version 8 and later, as rcssserver does (Player::parseMsg and
      // Coach::parseMsg; soccer-server-facts.md).
      const bool terminated = n > 0 && buf[n - 1] == '\0';
      std::string text(buf, static_cast<size_t>(n));
      if (size_t nul = text.find('\0'); nul != std::string::npos) text.resize(nul);
      if (fd == player_fd) {
        OnPlayerPort(from, text);
      } else if (fd == trainer_fd) {
        OnTrainerPort(from, text);
      } else if (fd == coach_fd) {
        OnCoachPort(from, text);
      } else {
        for (Client& c : clients) {
          if (c.fd != fd) continue;
          c.addr = from;  // replies follow the client
          if (!terminated && c.version >= 8 && !(c.kind != Client::Kind::kCoach && c.gone)) {
            Send(c, "(warning message_not_null_terminated)");
          }
          if (c.kind == Client::Kind::kPlayer) {
            if (!c.gone) OnPlayer(c, text);
          } else if (c.kind == Client::Kind::kTrainer) {
            if (!c.gone) OnTrainer(c, text);
          } else {
            OnCoach(c, text);
          }
          break;
        }
      }
    }
  }

  Clock::time_point next_tick = Clock::now();  // real time: the next 10 ms tick
  int tick = 0;                                // real time: the last tick, 1..30
};

UdpServer::UdpServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
UdpServer::~UdpServer() = default;

absl::StatusOr<std::unique_ptr<UdpServer>> UdpServer::Start(const ServerOptions& options) {
  auto impl = std::make_unique<Impl>(options);
  if (options.port != 0) {
    MURAL_ASSIGN_OR_RETURN(impl->player_fd, BindSocket(options.bind, options.port));
    MURAL_ASSIGN_OR_RETURN(impl->trainer_fd, BindSocket(options.bind, options.port + 1));
    MURAL_ASSIGN_OR_RETURN(impl->coach_fd, BindSocket(options.bind, options.port + 2));
  } else {
    // A free player port P whose P+1 and P+2 are free too: clients (ours and others')
    // find the trainer at P+1 as on the real server. Retried when a neighbour is taken.
    for (int attempt = 0; attempt < 64 && impl->coach_fd < 0; ++attempt) {
      MURAL_ASSIGN_OR_RETURN(const int p, BindSocket(options.bind, 0));
      const int port = PortOf(p);
      absl::StatusOr<int> t = port < 65534 ? BindSocket(options.bind, port + 1)
                                           : absl::UnavailableError("no port above");
      if (!t.ok()) {
        ::close(p);
        continue;
      }
      absl::StatusOr<int> c = BindSocket(options.bind, port + 2);
      if (!c.ok()) {
        ::close(p);
        ::close(*t);
        continue;
      }
      impl->player_fd = p;
      impl->trainer_fd = *t;
      impl->coach_fd = *c;
    }
    if (impl->coach_fd < 0) {
      return absl::UnavailableError("no three consecutive free UDP ports after 64 tries");
    }
  }
  if (!options.log_path.empty()) {
    // The log's parameters are the server's as run: synch_mode follows --synch.
    ServerParams logged = options.params;
    logged.synch_mode = options.synch;
    MURAL_ASSIGN_OR_RETURN(impl->log,
                           GameLogWriter::Open(options.log_path, logged,
                                               {.random_seed = options.seed,
                                                .player_types = impl->world.player_types(),
                                                .start = absl::Now(),
                                                .zone = absl::LocalTimeZone()}));
  }
  return std::unique_ptr<UdpServer>(new UdpServer(std::move(impl)));
}

int UdpServer::player_port() const { return PortOf(impl_->player_fd); }
int UdpServer::trainer_port() const { return PortOf(impl_->trainer_fd); }
int UdpServer::coach_port() const { return PortOf(impl_->coach_fd); }
int64_t UdpServer::cycles() const { return impl_->cycles; }

absl::Status UdpServer::Run(const std::atomic<bool>* stop) {
  Impl& s = *impl_;
  // Real time ticks on a 10 ms clock; simulator_step is 10 of them, as by default.
  const auto tick_length =
      std::chrono::microseconds(static_cast<int64_t>(s.options.params.simulator_step * 1000 / 10));
  std::vector<pollfd> fds;
  s.next_tick = Clock::now() + tick_length;
  while (!stop->load(std::memory_order_relaxed)) {
    // A game log the user asked for that cannot be written ends the server, saying why.
    if (!s.log_error.ok()) return s.log_error;
    fds.clear();
    for (int fd : {s.player_fd, s.trainer_fd, s.coach_fd}) fds.push_back({fd, POLLIN, 0});
    for (const Impl::Client& c : s.clients) fds.push_back({c.fd, POLLIN, 0});
    // Poll at most 20 ms, and not past the next thing the clock does.
    auto until = [](Clock::time_point t) {
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(t - Clock::now());
      return static_cast<int>(std::clamp<int64_t>(wait.count(), 0, 20));
    };
    int timeout_ms = 20;
    if (!s.options.synch) timeout_ms = until(s.next_tick);
    if (s.options.synch && s.cycle_open && s.AllDone()) timeout_ms = 0;
    if (s.options.synch && !s.cycle_open && s.HasPlayers()) timeout_ms = until(s.think_at);
    const int ready = ::poll(fds.data(), fds.size(), timeout_ms);
    if (ready < 0 && errno != EINTR) return Errno("poll");
    for (const pollfd& p : fds) {
      if (p.revents & POLLIN) s.Receive(p.fd);
    }
    if (s.options.synch) {
      if (!s.cycle_open) {
        if (s.HasPlayers() && Clock::now() >= s.think_at) s.SendThink();
      } else if (s.AllDone()) {
        s.StepAndSend();
      }
      continue;
    }
    // Real time: ticks from the server's start, before kick-off too (the clock stands at 0
    // and nothing moves, but connected players get sense_body and see every cycle, as from
    // rcssserver), so a client can look around before play. A loop that fell more than a
    // sequence behind skips ahead rather than run catch-up cycles, as StandardTimer does.
    const Clock::time_point now = Clock::now();
    if (now - s.next_tick > 30 * tick_length) s.next_tick = now;
    while (now >= s.next_tick) {
      s.RealTimeTick();
      s.next_tick += tick_length;
    }
  }
  if (s.log) return s.log->Close();
  return absl::OkStatus();
}

}  // namespace mural::sim
