// The in-process connection against the UDP one on a real `mural sim serve --synch`
// process: the same seed and commands give the same messages, so an agent cannot tell them
// apart.
#include "arena/in_process_connection.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "agent/skills/agenda.h"
#include "agent/skills/goto_position.h"
#include "agent/skills/watch_ball.h"
#include "gtest/gtest.h"
#include "tests/common/mural_process.h"

namespace mural::arena {
namespace {

TEST(InProcessConnectionTest, TheInitReplyIsTheServers) {
  sim::World world(sim::ServerParams(), 5);
  const int ref = *world.Connect("Ref", false, 15);
  const int opp = *world.Connect("Opp", false, 15);
  const protocol::InitReply local_ref = ConnectInProcess(&world, ref)->init();
  const protocol::InitReply local_opp = ConnectInProcess(&world, opp)->init();

  testing::SimServer server({"--synch", "--seed", "5"});
  ASSERT_TRUE(server.ok());
  absl::StatusOr<std::unique_ptr<agent::ServerConnection>> udp_ref =
      agent::ConnectUdp("127.0.0.1", server.player_port, "Ref", false, 15);
  ASSERT_TRUE(udp_ref.ok()) << udp_ref.status();
  absl::StatusOr<std::unique_ptr<agent::ServerConnection>> udp_opp =
      agent::ConnectUdp("127.0.0.1", server.player_port, "Opp", false, 15);
  ASSERT_TRUE(udp_opp.ok()) << udp_opp.status();
  for (const auto& [local, udp] :
       {std::pair(local_ref, (*udp_ref)->init()), std::pair(local_opp, (*udp_opp)->init())}) {
    EXPECT_EQ(local.side, udp.side);
    EXPECT_EQ(local.unum, udp.unum);
    EXPECT_EQ(local.play_mode, udp.play_mode);
  }
  EXPECT_EQ(local_ref.side, protocol::Side::kLeft);
  EXPECT_EQ(local_opp.side, protocol::Side::kRight);
  EXPECT_EQ(local_ref.play_mode, "before_kick_off");
}

TEST(InProcessConnectionTest, ReceiveTakesACycleOnceAndSendCommandsTheWorld) {
  sim::World world(sim::ServerParams(), 5);
  const int id = *world.Connect("Ref", false, 15);
  std::unique_ptr<agent::ServerConnection> c = ConnectInProcess(&world, id);
  world.Step();
  absl::StatusOr<std::vector<protocol::ServerMessage>> cycle = c->Receive();
  ASSERT_TRUE(cycle.ok()) << cycle.status();
  bool body = false;
  for (const protocol::ServerMessage& m : *cycle)
    body |= std::holds_alternative<protocol::SenseBody>(m);
  EXPECT_TRUE(body);
  absl::StatusOr<std::vector<protocol::ServerMessage>> again = c->Receive();
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(again->empty());  // taken already
  ASSERT_TRUE(c->Send({sim::Turn(30)}).ok());
  EXPECT_EQ(world.player(id).turn_count, 1);
}

void SendTo(int port, const std::string& text) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  ::sendto(fd, text.c_str(), text.size() + 1, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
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
  agenda.Push(std::make_unique<agent::GotoPosition>(agent::Vec2(0, 3), 0.7));
  std::vector<std::string> finished;
  for (int cycle = 0; cycle < 80; ++cycle) {
    absl::StatusOr<std::vector<protocol::ServerMessage>> messages = connection.Receive();
    if (!messages.ok()) return -1;
    for (const protocol::ServerMessage& m : *messages) wm.Update(m);
    std::vector<protocol::PlayerCommand> commands = agenda.Step(wm, &finished);
    wm.NoteSent(commands);  // as every driver of an agent does: its turns show after the step
    if (!connection.Send(commands).ok()) return -1;
    for (const std::string& f : finished) {
      if (f == "goto-position:ok") return cycle;
    }
    step();
  }
  return -1;
}

TEST(InProcessConnectionTest, ASkillRunsAsItDoesOverUdp) {
  // In process.
  sim::World world(sim::ServerParams(), 5);
  const int id = *world.Connect("Ref", false, 15);
  world.Trainer(sim::MovePlayer("Ref", 1, -10, 0, 0));
  world.Trainer(sim::MoveBall(30, 30));
  world.Trainer(sim::ChangeMode("play_on"));
  std::unique_ptr<agent::ServerConnection> local = ConnectInProcess(&world, id);
  const int local_cycles = GotoThrough(*local, [&] { world.Step(); });
  EXPECT_GT(local_cycles, 0);
  EXPECT_LT((world.player(id).pos - agent::Vec2(0, 3)).norm(), 1.0);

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
}  // namespace mural::arena
