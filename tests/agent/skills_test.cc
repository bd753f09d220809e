// Skills in the simulator with fixed seeds, judged by its ground truth; and the same skill
// over UDP against a real `mural sim serve` process.
#include "agent/skills/skills.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <regex>
#include <string>

#include "gtest/gtest.h"
#include "tests/common/mural_process.h"
#include "worker/in_process_connection.h"
#include "worker/skill_trials.h"

namespace mural::worker {
namespace {

int Successes(const std::function<absl::StatusOr<bool>(uint64_t)>& trial) {
  int n = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const absl::StatusOr<bool> ok = trial(seed);
    EXPECT_TRUE(ok.ok()) << ok.status();
    n += ok.value_or(false) ? 1 : 0;
  }
  return n;
}

TEST(SkillsTest, APassReachesAStationaryTeammate) {
  EXPECT_GE(Successes([](uint64_t s) { return PassTrial(s, 15, false); }), 9);
}

TEST(SkillsTest, InterceptingAMovingBall) {
  EXPECT_GE(Successes([](uint64_t s) { return InterceptTrial(s); }), 9);
}

TEST(SkillsTest, ADribbleEndsWithinItsTolerance) {
  EXPECT_GE(Successes([](uint64_t s) {
              int cycles = 0;
              absl::StatusOr<bool> ok = DribbleTrial(s, &cycles);
              return ok.ok() ? absl::StatusOr<bool>(*ok && cycles > 0) : ok;
            }),
            8);
}

TEST(SkillsTest, GotoAvoidsABlockingPlayer) {
  SkillArena arena(11);
  const int me = arena.AddAgent("Ref", {-10, 0}, 0);
  const int blocker = arena.AddAgent("Opp", {-5, 0}, 180);
  arena.PlaceBall({30, 30});
  arena.Start();
  arena.Run(3);
  ASSERT_FALSE(arena.model(me).Opponents().empty());  // it has seen the blocker
  arena.agenda(me).Push(std::make_unique<agent::GotoPosition>(Vec2(0, 0), 0.7));
  double closest = 100;
  bool arrived = false;
  for (int c = 0; c < 60 && !arrived; ++c) {
    arena.Step();
    closest = std::min(closest, (arena.truth(me).pos - arena.truth(blocker).pos).norm());
    for (const std::string& f : arena.finished(me)) arrived |= f == "goto-position:ok";
  }
  EXPECT_TRUE(arrived);
  EXPECT_GT(closest, 0.6);  // never touched (players collide below 2 * 0.3 m)
  EXPECT_LT(arena.truth(me).pos.norm(), 1.2);
}

// --- The same skill over UDP -------------------------------------------------------------

void SendTo(int port, const std::string& text) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  ::sendto(fd, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  pollfd p{fd, POLLIN, 0};
  char buf[4096];
  if (::poll(&p, 1, 2000) > 0) (void)::recv(fd, buf, sizeof buf, 0);  // the (ok ...)
  ::close(fd);
}

// Runs GotoPosition from (-10, 0) to (0, 3) through `connection`, stepping with `step`;
// returns the cycles to success (or -1).
int GotoThrough(agent::ServerConnection& connection, const std::function<void()>& step) {
  agent::WorldModel wm({.team = "Ref"});
  agent::Agenda agenda(std::make_unique<agent::WatchBall>());
  agenda.Push(std::make_unique<agent::GotoPosition>(Vec2(0, 3), 0.7));
  std::vector<std::string> finished;
  for (int cycle = 0; cycle < 80; ++cycle) {
    absl::StatusOr<std::vector<protocol::ServerMessage>> messages = connection.Receive();
    if (!messages.ok()) return -1;
    for (const protocol::ServerMessage& m : *messages) wm.Update(m);
    std::vector<protocol::PlayerCommand> commands = agenda.Step(wm, &finished);
    if (!connection.Send(commands).ok()) return -1;
    for (const std::string& f : finished) {
      if (f == "goto-position:ok") return cycle;
    }
    step();
  }
  return -1;
}

TEST(SkillsTest, TheSameSkillInProcessAndOverUdp) {
  // In process.
  sim::World world(sim::ServerParams(), 5);
  const int id = *world.Connect("Ref", false, 15);
  world.Trainer(sim::MovePlayer("Ref", 1, -10, 0, 0));
  world.Trainer(sim::MoveBall(30, 30));
  world.Trainer(sim::ChangeMode("play_on"));
  std::unique_ptr<agent::ServerConnection> local = ConnectInProcess(&world, id);
  const int local_cycles = GotoThrough(*local, [&] { world.Step(); });
  EXPECT_GT(local_cycles, 0);
  EXPECT_LT((world.player(id).pos - Vec2(0, 3)).norm(), 1.0);

  // Over UDP, against a real server process in synch mode.
  testing::SimServer server({"--synch", "--seed", "5"});
  ASSERT_TRUE(server.ok());
  absl::StatusOr<std::unique_ptr<agent::ServerConnection>> udp =
      agent::ConnectUdp("127.0.0.1", server.player_port, "Ref", false, 15);
  ASSERT_TRUE(udp.ok()) << udp.status();
  EXPECT_EQ((*udp)->init().unum, 1);
  SendTo(server.trainer_port, "(move (player Ref 1) -10 0 0)");
  SendTo(server.trainer_port, "(move (ball) 30 30)");
  SendTo(server.trainer_port, "(change_mode play_on)");
  const int udp_cycles = GotoThrough(**udp, [] {});
  // Same seed, same commands, same messages: the very same run.
  EXPECT_EQ(udp_cycles, local_cycles);
}

}  // namespace
}  // namespace mural::worker
