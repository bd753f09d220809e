// Protocol conversations with a real `mural sim serve` process over real UDP on loopback:
// the server is started by the test on free ports and stopped by its PID.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/protocol/codec.h"
#include "sim/world.h"
#include "tests/common/mural_process.h"

namespace mural::sim {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// A UDP client socket on loopback that remembers where the server answered from.
class UdpClient {
 public:
  explicit UdpClient(int port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    server_.sin_family = AF_INET;
    server_.sin_port = htons(static_cast<uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &server_.sin_addr);
  }
  ~UdpClient() { ::close(fd_); }

  // NUL-terminated, as Soccer Server clients send.
  void Send(const std::string& text) { SendBytes(text + std::string(1, '\0')); }
  // Exactly these bytes (a datagram without its NUL, as a careless client sends).
  void SendBytes(const std::string& bytes) {
    ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&server_),
             sizeof server_);
  }

  // The next message, or nullopt after `timeout_ms` without one. Replies come from the
  // client's dedicated port: later sends go there, as the protocol requires.
  std::optional<std::string> Receive(int timeout_ms = 5000) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return std::nullopt;
    char buf[16384];
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n <= 0) return std::nullopt;
    server_ = from;
    std::string text(buf, static_cast<size_t>(n));
    if (!text.empty() && text.back() == '\0') text.pop_back();
    return text;
  }

  // Skips messages until one starts with `prefix`.
  std::optional<std::string> ReceiveStartingWith(const std::string& prefix, int max = 50) {
    for (int i = 0; i < max; ++i) {
      std::optional<std::string> m = Receive();
      if (!m) return std::nullopt;
      if (m->rfind(prefix, 0) == 0) return m;
    }
    return std::nullopt;
  }

 private:
  int fd_;
  sockaddr_in server_{};
};

// `mural sim serve --port 0 ARGS...` on free ports.
class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> extra) : server_(std::move(extra)) {}
  bool ok() const { return server_.ok(); }
  int player_port() const { return server_.player_port; }
  int trainer_port() const { return server_.trainer_port; }
  int coach_port() const { return server_.coach_port; }

 private:
  testing::SimServer server_;
};

// The trainer's init and what follows it, up to the last player_type: true when the server
// said (init ok).
bool JoinAsTrainer(UdpClient& trainer) {
  trainer.Send("(init (version 15))");
  if (trainer.Receive().value_or("") != "(init ok)") return false;
  return trainer.ReceiveStartingWith("(player_type (id 17)").has_value();
}

// A server.conf with the noise off, so that positions can be checked by hand.
std::string NoiseOffConfig() {
  char dir[] = "/tmp/mural_udp_test.XXXXXX";
  if (!::mkdtemp(dir)) return "";
  const std::string path = std::string(dir) + "/server.conf";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("# noise off\nserver::player_rand = 0\nserver::ball_rand = 0\nkick_rand 0\n", f);
  std::fclose(f);
  return path;
}

TEST(UdpServerTest, PlayerAndTrainerConversationInSynchMode) {
  const std::string config = NoiseOffConfig();
  ServerProcess server({"--synch", "--seed", "5", "--config", config});
  ASSERT_TRUE(server.ok());

  UdpClient player(server.player_port());
  player.Send("(init Ref (version 15))");
  std::optional<std::string> init = player.Receive();
  ASSERT_TRUE(init);
  EXPECT_EQ(*init, "(init l 1 before_kick_off)");
  std::optional<std::string> params = player.Receive();
  ASSERT_TRUE(params);
  EXPECT_THAT(*params, StartsWith("(server_param (audio_cut_dist 50)"));
  EXPECT_THAT(*params, HasSubstr("(ball_decay 0.94)"));
  // The port it listens on (it said 6000 whatever --port was).
  EXPECT_THAT(*params, HasSubstr(absl::StrCat("(port ", server.player_port(), ")")));
  const std::string player_param = player.Receive().value_or("");
  EXPECT_THAT(player_param, StartsWith("(player_param "));
  EXPECT_THAT(player_param, HasSubstr("(player_types 18)"));
  EXPECT_THAT(player_param, HasSubstr("(random_seed 5)"));
  // The server's 18 types, drawn from its seed (facts §2.3), type 0 the defaults.
  EXPECT_THAT(player.Receive().value_or(""),
              StartsWith("(player_type (id 0)(player_speed_max 1.05)(stamina_inc_max 45)"
                         "(player_decay 0.4)"));
  for (int id = 1; id < 18; ++id) {
    EXPECT_THAT(player.Receive().value_or(""),
                StartsWith(absl::StrCat("(player_type (id ", id, ")(player_speed_max 1.05)")));
  }
  // Then, as from rcssserver, the sense_body of cycle 0, and (think) after the
  // before-kick-off pause: cycles run from the first player on, before kick-off too
  // (facts §7), and the clock stands until it is done.
  EXPECT_THAT(player.Receive().value_or(""),
              StartsWith("(sense_body 0 (view_mode high normal) (stamina 8000 1 130600)"));
  EXPECT_EQ(player.Receive().value_or(""), "(think)");

  UdpClient trainer(server.trainer_port());
  ASSERT_TRUE(JoinAsTrainer(trainer));
  trainer.Send("(move (player Ref 1) -10 0 0 0 0)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok move)");
  trainer.Send("(move (ball) 30 30)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok move)");
  trainer.Send("(change_mode play_on)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok change_mode)");

  // Play is on: the player hears the referee at once; its cycle is still open.
  EXPECT_EQ(player.Receive().value_or(""), "(hear 0 referee play_on)");

  // Bad input gets the server's error and changes nothing.
  player.Send("(frobnicate 1)");
  EXPECT_EQ(player.Receive().value_or(""), "(error unknown_command)");
  player.Send("(dash");
  EXPECT_EQ(player.Receive().value_or(""), "(error illegal_command_form)");
  player.Send(std::string("\x01\x02\xff", 3));
  EXPECT_EQ(player.Receive().value_or(""), "(error illegal_command_form)");

  // Nothing advances until the player is done.
  EXPECT_FALSE(player.Receive(300).has_value());

  player.Send("(dash 100)(done)");
  std::optional<std::string> sb = player.Receive();
  ASSERT_TRUE(sb);
  // Dash 100 from rest: accel 0.6, after decay 0.24; stamina 8000 - 100 + 45.
  EXPECT_THAT(*sb, StartsWith("(sense_body 1 (view_mode high normal) (stamina 7945 1 130555) "
                              "(speed 0.24 0) (head_angle 0) (kick 0) (dash 1)"));
  ASSERT_TRUE(player.ReceiveStartingWith("(think)"));

  trainer.Send("(look)");
  std::optional<std::string> look = trainer.Receive();
  ASSERT_TRUE(look);
  EXPECT_THAT(*look, HasSubstr("((p \"Ref\" 1) -9.4 0 0.24 0 0 0)"));
  EXPECT_THAT(*look, StartsWith("(ok look 1 "));

  trainer.Send("(bogus)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(error unknown_command)");
  trainer.Send("(move (ghost) 1 2)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(error illegal_object_form)");

  // Still serving: another cycle.
  player.Send("(done)");
  std::optional<std::string> sb2 = player.ReceiveStartingWith("(sense_body");
  ASSERT_TRUE(sb2);
  EXPECT_THAT(*sb2, StartsWith("(sense_body 2 "));
  std::remove(config.c_str());
  ::rmdir(config.substr(0, config.rfind('/')).c_str());
}

// The trainer port as rcssserver's: one offline coach at a time (Stadium::parseCoachInit),
// one command per datagram (Coach::parse_command executes the first and ignores the rest);
// our server also lets a trainer leave with (bye), which rcssserver answers with an error
// whose refused datagram drops the trainer there.
TEST(UdpServerTest, TheTrainerPortTakesOneTrainerAndOneCommandPerDatagram) {
  ServerProcess server({"--synch"});
  ASSERT_TRUE(server.ok());
  UdpClient trainer(server.trainer_port());
  ASSERT_TRUE(JoinAsTrainer(trainer));
  UdpClient second(server.trainer_port());
  second.Send("(init (version 15))");
  EXPECT_EQ(second.Receive().value_or(""), "(error already_have_offline_coach)");

  trainer.Send("(move (ball) 10 10)(move (ball) 20 20)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok move)");
  EXPECT_FALSE(trainer.Receive(300).has_value());  // the second command was not executed
  trainer.Send("(look)");
  std::optional<std::string> look = trainer.Receive();
  ASSERT_TRUE(look);
  EXPECT_THAT(*look, HasSubstr("((b) 10 10 0 0)"));

  trainer.Send("(bye)");
  EXPECT_FALSE(trainer.Receive(300).has_value());  // gone, unanswered
  UdpClient third(server.trainer_port());
  third.Send("(init (version 15))");
  EXPECT_EQ(third.Receive().value_or(""), "(init ok)");
}

// rcssserver executes a datagram whose last byte is not NUL, after a warning to clients of
// version 8 and later (Player::parseMsg, Coach::parseMsg): players and the trainer alike.
TEST(UdpServerTest, ADatagramWithoutItsNulIsExecutedAfterAWarning) {
  ServerProcess server({"--synch"});
  ASSERT_TRUE(server.ok());
  UdpClient trainer(server.trainer_port());
  ASSERT_TRUE(JoinAsTrainer(trainer));
  trainer.SendBytes("(move (ball) 30 30)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(warning message_not_null_terminated)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok move)");
  trainer.Send("(move (ball) 20 20)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok move)");  // no warning with the NUL
  trainer.Send("(look)");
  EXPECT_THAT(trainer.Receive().value_or(""), HasSubstr("((b) 20 20 "));

  UdpClient v15(server.player_port()), v7(server.player_port());
  v15.Send("(init Ref (version 15))");
  v7.Send("(init Ref (version 7))");
  for (UdpClient* c : {&v15, &v7}) ASSERT_TRUE(c->ReceiveStartingWith("(think)"));
  v15.SendBytes("(frobnicate 1)");
  EXPECT_EQ(v15.Receive().value_or(""), "(warning message_not_null_terminated)");
  EXPECT_EQ(v15.Receive().value_or(""), "(error unknown_command)");
  v7.SendBytes("(frobnicate 1)");  // a version 7 client gets no warning
  EXPECT_EQ(v7.Receive().value_or(""), "(error unknown_command)");
  // The unterminated (turn 30)(done) of each is executed: the cycle ends (before kick-off
  // the clock stands at 0), the turn counted.
  v15.SendBytes("(turn 30)(done)");
  EXPECT_EQ(v15.Receive().value_or(""), "(warning message_not_null_terminated)");
  v7.SendBytes("(turn 30)(done)");
  for (UdpClient* c : {&v15, &v7}) {
    std::optional<std::string> sb = c->ReceiveStartingWith("(sense_body 0 ");
    ASSERT_TRUE(sb);
    EXPECT_THAT(*sb, HasSubstr("(turn 1)"));
  }
}

TEST(UdpServerTest, SynchModeWaitsForEveryPlayerAndTheTrainerEye) {
  ServerProcess server({"--synch"});
  ASSERT_TRUE(server.ok());
  UdpClient a(server.player_port()), b(server.player_port());
  a.Send("(init A (version 15))");
  EXPECT_EQ(a.Receive().value_or(""), "(init l 1 before_kick_off)");
  // The first player opens a cycle before kick-off.
  ASSERT_TRUE(a.ReceiveStartingWith("(think)"));
  // Who joins during a cycle is waited for from the next one on: b, and the trainer's eye.
  b.Send("(init B (version 15))");
  EXPECT_EQ(b.Receive().value_or(""), "(init r 1 before_kick_off)");
  UdpClient trainer(server.trainer_port());
  trainer.Send("(init (version 15))");
  ASSERT_TRUE(trainer.ReceiveStartingWith("(player_type (id 17)"));
  trainer.Send("(eye on)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok eye on)");
  a.Send("(done)");
  // The clock stands before kick-off: the step is cycle 0 again, and everyone is asked.
  std::optional<std::string> sb0 = a.ReceiveStartingWith("(sense_body");
  ASSERT_TRUE(sb0);
  EXPECT_THAT(*sb0, StartsWith("(sense_body 0 "));
  ASSERT_TRUE(a.ReceiveStartingWith("(think)"));
  ASSERT_TRUE(b.ReceiveStartingWith("(think)"));
  ASSERT_TRUE(trainer.ReceiveStartingWith("(think)"));

  trainer.Send("(change_mode play_on)");
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok change_mode)");
  a.Send("(done)");
  b.Send("(done)");
  // The trainer's eye is on: no step until it is done too (a hears the referee, no more).
  EXPECT_EQ(a.Receive().value_or(""), "(hear 0 referee play_on)");
  EXPECT_FALSE(a.Receive(300).has_value());
  trainer.Send("(done)");
  std::optional<std::string> sb = a.ReceiveStartingWith("(sense_body");
  ASSERT_TRUE(sb);
  EXPECT_THAT(*sb, StartsWith("(sense_body 1 "));
  std::optional<std::string> global = trainer.ReceiveStartingWith("(see_global 1");
  ASSERT_TRUE(global);
  EXPECT_THAT(*global, StartsWith("(see_global 1 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 0 0 0 0)"));
}

// In synch mode the players' commands of a cycle are executed at the step in client order,
// not as their datagrams arrive: a turn draws the simulator's noise (player_rand) when it is
// executed, and executed on arrival two players' turns drew it in whatever order the
// datagrams came, so the same trial ended differently from run to run. Here the two players
// send the same turns in the two orders, on two servers of one seed: the bodies must agree
// (executed on arrival they came out swapped: A -168 and B -171, then A -171 and B -168).
TEST(UdpServerTest, SynchModeExecutesACyclesCommandsInClientOrder) {
  std::vector<std::string> looks;
  for (const bool a_first : {true, false}) {
    ServerProcess server({"--synch", "--seed", "7"});
    ASSERT_TRUE(server.ok());
    UdpClient a(server.player_port()), b(server.player_port());
    a.Send("(init A (version 15))");
    ASSERT_TRUE(a.ReceiveStartingWith("(think)"));
    b.Send("(init B (version 15))");
    ASSERT_TRUE(b.ReceiveStartingWith("(init"));
    UdpClient trainer(server.trainer_port());
    trainer.Send("(init (version 15))");
    ASSERT_TRUE(trainer.ReceiveStartingWith("(player_type (id 17)"));
    trainer.Send("(change_mode play_on)");
    ASSERT_TRUE(trainer.ReceiveStartingWith("(ok change_mode)"));
    a.Send("(done)");  // the cycle a opened; b is asked from the next one
    ASSERT_TRUE(a.ReceiveStartingWith("(think)"));
    ASSERT_TRUE(b.ReceiveStartingWith("(think)"));
    UdpClient* first = a_first ? &a : &b;
    UdpClient* second = a_first ? &b : &a;
    first->Send("(turn 180)(done)");
    // Let the first datagram be taken before the second is sent.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    second->Send("(turn 180)(done)");
    ASSERT_TRUE(a.ReceiveStartingWith("(think)"));
    trainer.Send("(look)");
    std::optional<std::string> look = trainer.ReceiveStartingWith("(ok look");
    ASSERT_TRUE(look);
    looks.push_back(*look);
  }
  EXPECT_EQ(looks[0], looks[1]);
  // And the turns had noise (player_rand 0.1): 180 turned the bodies by other amounts.
  EXPECT_THAT(looks[0], Not(HasSubstr(" 180 0)")));
  EXPECT_THAT(looks[0], Not(HasSubstr(" -180 0)")));
}

// Sense_body fields by client version (facts sheet §5).
TEST(UdpServerTest, ProtocolVersions8And19) {
  ServerProcess server({"--synch"});
  ASSERT_TRUE(server.ok());
  UdpClient v8(server.player_port()), v19(server.player_port());
  v8.Send("(init Old (version 8))");
  v19.Send("(init Old (version 19))");
  EXPECT_EQ(v8.Receive().value_or(""), "(init l 1 before_kick_off)");
  EXPECT_EQ(v19.Receive().value_or(""), "(init l 2 before_kick_off)");
  UdpClient trainer(server.trainer_port());
  trainer.Send("(change_mode play_on)");  // anonymous trainer: executed, answered
  EXPECT_EQ(trainer.Receive().value_or(""), "(ok change_mode)");
  v8.Send("(done)");
  v19.Send("(done)");
  std::optional<std::string> s8 = v8.ReceiveStartingWith("(sense_body");
  std::optional<std::string> s19 = v19.ReceiveStartingWith("(sense_body");
  ASSERT_TRUE(s8 && s19);
  // v8: two stamina values, arm/focus/tackle, no collision or foul.
  EXPECT_THAT(*s8, HasSubstr("(stamina 8000 1) (speed"));
  EXPECT_THAT(*s8, HasSubstr("(tackle (expires 0) (count 0)))"));
  EXPECT_THAT(*s8, ::testing::Not(HasSubstr("collision")));
  // v19: capacity, change_focus, collision, foul and focus_point.
  EXPECT_THAT(*s19, HasSubstr("(stamina 8000 1 130600)"));
  EXPECT_THAT(*s19, HasSubstr("(change_view 0) (change_focus 0) (arm"));
  EXPECT_THAT(*s19, HasSubstr("(foul (charged 0) (card none)) (focus_point 0 0))"));
  // Errors for bad inits on the public port.
  UdpClient bad(server.player_port());
  bad.Send("(init Old (version 3))");
  EXPECT_EQ(bad.Receive().value_or(""),
            "(error no_more_player_or_goalie_or_illegal_client_version)");
  bad.Send("(init Third (version 15))");
  EXPECT_EQ(bad.Receive().value_or(""), "(init r 1 play_on)");
}

// The UDP face and the in-process face emit the same messages for the same seed and
// commands.
TEST(UdpServerTest, SameMessagesAsTheInProcessWorld) {
  ServerProcess server({"--synch", "--seed", "42"});
  ASSERT_TRUE(server.ok());
  UdpClient player(server.player_port());
  player.Send("(init Ref (version 15))");
  ASSERT_TRUE(player.ReceiveStartingWith("(player_type (id 17)"));
  UdpClient trainer(server.trainer_port());
  trainer.Send("(move (ball) 1 2 0 0.5 -0.2)");
  ASSERT_TRUE(trainer.Receive());
  trainer.Send("(move (player Ref 1) -3 1 30)");
  ASSERT_TRUE(trainer.Receive());
  trainer.Send("(change_mode play_on)");
  ASSERT_TRUE(trainer.Receive());

  ServerParams params;
  World world(params, 42);
  const int me = *world.Connect("Ref", false, 15);
  world.Trainer(MoveBall(1, 2, 0.5, -0.2));
  world.Trainer(MovePlayer("Ref", 1, -3, 1, 30));
  world.Trainer(ChangeMode("play_on"));
  // The sense_body of connecting and the referee's announcement, which the server sent at
  // once.
  const std::vector<protocol::ServerMessage> heard = world.TakeMessages(me);
  ASSERT_EQ(heard.size(), 2u);
  const std::string sense_body_0 = protocol::FormatServerMessage(heard[0], 15);
  EXPECT_THAT(sense_body_0, StartsWith("(sense_body 0 "));
  EXPECT_EQ(protocol::FormatServerMessage(heard[1], 15), "(hear 0 referee play_on)");

  const std::vector<std::string> script = {
      "(dash 80)", "(turn 20)",   "(dash 100 30)",           "(turn_neck 40)",
      "(dash 60)", "(kick 50 0)", "(change_view wide high)", "(dash 100)"};
  // The sense_body of cycle 0 came after the params; the referee's play_on is heard at
  // once, and the first (think) comes 50 ms after the init, before or after it.
  EXPECT_EQ(player.ReceiveStartingWith("(sense_body 0 ").value_or(""), sense_body_0);
  std::vector<std::string> opening = {player.Receive().value_or(""), player.Receive().value_or("")};
  std::sort(opening.begin(), opening.end());
  EXPECT_THAT(opening, ElementsAre("(hear 0 referee play_on)", "(think)"));
  for (const std::string& cmd : script) {
    player.Send(cmd + "(done)");
    absl::StatusOr<std::vector<protocol::PlayerCommand>> parsed =
        protocol::ParsePlayerCommands(cmd);
    ASSERT_TRUE(parsed.ok());
    for (const auto& c : *parsed) ASSERT_TRUE(world.Command(me, c).ok());
    world.Step();
    std::vector<std::string> expected;
    for (const protocol::ServerMessage& m : world.TakeMessages(me)) {
      expected.push_back(protocol::FormatServerMessage(m, 15));
    }
    expected.push_back("(think)");
    for (const std::string& e : expected) {
      std::optional<std::string> got = player.Receive();
      ASSERT_TRUE(got) << "waiting for " << e;
      EXPECT_EQ(*got, e) << "after " << cmd;
    }
  }
}

}  // namespace
}  // namespace mural::sim

namespace mural::sim {
namespace {

std::string ReadFile(const std::string& path) {
  std::string out;
  FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  std::fclose(f);
  return out;
}

// Real-time mode steps on its own clock; the game log is written and closed on SIGTERM.
// The real server runs its cycles from its start: a player that connected gets sense_body
// and see every cycle before kick-off, the time standing at 0.
TEST(UdpServerTest, RealTimeCyclesRunBeforeKickOff) {
  ServerProcess server({});
  ASSERT_TRUE(server.ok());
  UdpClient player(server.player_port());
  player.Send("(init Ref (version 15))");
  ASSERT_TRUE(player.ReceiveStartingWith("(player_type (id 17)"));
  int sense_bodies = 0, sees = 0;
  for (int i = 0; i < 60 && (sense_bodies < 3 || sees < 1); ++i) {
    std::optional<std::string> m = player.Receive(2000);
    ASSERT_TRUE(m) << "nothing from a real-time server before kick-off";
    if (m->rfind("(sense_body 0 ", 0) == 0) ++sense_bodies;
    if (m->rfind("(see 0 ", 0) == 0) ++sees;
    EXPECT_THAT(*m, Not(StartsWith("(sense_body 1 "))) << "the clock moved before kick-off";
  }
  EXPECT_GE(sense_bodies, 3);
  EXPECT_GE(sees, 1);
}

TEST(UdpServerTest, RealTimeModeAndGameLog) {
  char dir[] = "/tmp/mural_udp_log.XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string log = std::string(dir) + "/game.rcg";
  {
    ServerProcess server({"--log", log});
    ASSERT_TRUE(server.ok());
    UdpClient player(server.player_port());
    player.Send("(init Ref (version 15))");
    ASSERT_TRUE(player.ReceiveStartingWith("(player_type (id 17)"));
    UdpClient trainer(server.trainer_port());
    trainer.Send("(change_mode play_on)");
    EXPECT_EQ(trainer.Receive().value_or(""), "(ok change_mode)");
    // No (done) is ever sent: cycles come anyway, numbered one after another.
    std::optional<std::string> first = player.ReceiveStartingWith("(sense_body");
    std::optional<std::string> second = player.ReceiveStartingWith("(sense_body");
    ASSERT_TRUE(first && second);
    const int t1 = std::stoi(first->substr(12)), t2 = std::stoi(second->substr(12));
    EXPECT_EQ(t2, t1 + 1);
  }  // SIGTERM, waited for
  const std::string text = ReadFile(log);
  EXPECT_EQ(text.rfind("ULG5\n", 0), 0u);
  EXPECT_NE(text.find("\n(show "), std::string::npos);
  EXPECT_NE(text.find("((l 1) 0 0x1 "), std::string::npos);
  std::remove(log.c_str());
  ::rmdir(dir);
}

}  // namespace
}  // namespace mural::sim
