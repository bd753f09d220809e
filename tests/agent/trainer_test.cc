// The trainer client against a scripted Soccer Server peer over real UDP on loopback (port 0):
// what it puts on the wire (every datagram NUL-terminated, as rcssserver's clients send) and
// how it matches replies to commands, with the replies the real server sends in the order it
// sends them: a warning about a datagram without its NUL, a late (ok ...) of an earlier
// command, errors and other warnings.
#include "agent/trainer.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mural::agent {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A UDP socket on 127.0.0.1:0 that plays the server's side of a script: for each step it
// waits for one datagram, keeps its bytes as received, and answers with the step's replies
// (each NUL-terminated, as the server sends) from the same port.
class ScriptedServer {
 public:
  struct Step {
    std::vector<std::string> replies;
  };

  explicit ScriptedServer(std::vector<Step> script) : script_(std::move(script)) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { Serve(); });
  }
  ~ScriptedServer() {
    thread_.join();
    ::close(fd_);
  }

  int port() const { return port_; }
  // The datagrams received, byte for byte.
  std::vector<std::string> received() {
    absl::MutexLock lock(&mu_);
    return received_;
  }

 private:
  void Serve() {
    for (const Step& step : script_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 10000) <= 0) return;  // the client gave up: the test fails on its own
      char buf[4096];
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n =
          ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n < 0) return;
      {
        absl::MutexLock lock(&mu_);
        received_.emplace_back(buf, static_cast<size_t>(n));
      }
      for (std::string reply : step.replies) {
        reply.push_back('\0');
        ::sendto(fd_, reply.data(), reply.size(), 0, reinterpret_cast<sockaddr*>(&from), len);
      }
    }
  }

  const std::vector<Step> script_;
  int fd_ = -1;
  int port_ = 0;
  std::thread thread_;
  absl::Mutex mu_;
  std::vector<std::string> received_ ABSL_GUARDED_BY(mu_);
};

// What a server sends after a trainer's init: the reply, then its parameters.
const ScriptedServer::Step kInit = {
    {"(init ok)", "(server_param (ball_decay 0.94))", "(player_param (player_types 18))"}};

TEST(TrainerClientTest, EveryDatagramEndsWithOneNul) {
  ScriptedServer server({kInit, {{"(ok move)"}}, {{"(ok change_mode)"}}});
  absl::StatusOr<std::unique_ptr<TrainerClient>> t =
      TrainerClient::Connect("127.0.0.1", server.port(), 15, 5000);
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_TRUE((*t)->MoveBall(30, 30).ok());
  ASSERT_TRUE((*t)->ChangeMode("play_on").ok());
  using namespace std::string_literals;
  EXPECT_THAT(server.received(),
              ElementsAre("(init (version 15))\0"s, "(move (ball) 30 30 0 0 0)\0"s,
                          "(change_mode play_on)\0"s));
}

// A move carries the shortest text that reads back as the same double, as the server parses
// it: six significant digits would put a UDP trial's ball micrometres from the in-process
// one, and the two trials would part from the first kick (Givengo, 3 opponents, index 0).
TEST(TrainerClientTest, MovesCarryEveryDigitTheirNumbersNeed) {
  ScriptedServer server({kInit, {{"(ok move)"}}, {{"(ok move)"}}});
  absl::StatusOr<std::unique_ptr<TrainerClient>> t =
      TrainerClient::Connect("127.0.0.1", server.port(), 15, 5000);
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_TRUE((*t)->MoveBall(1.0 / 3, -17.6686, 0.1 + 0.2, 1.93075).ok());
  ASSERT_TRUE((*t)->MovePlayer("Opp", 2, -22.352200000000003, 0.5934, -63.07407).ok());
  using namespace std::string_literals;
  EXPECT_THAT(
      server.received(),
      ElementsAre("(init (version 15))\0"s,
                  "(move (ball) 0.3333333333333333 -17.6686 0 0.30000000000000004 1.93075)\0"s,
                  "(move (player Opp 2) -22.352200000000003 0.5934 -63.07407 0 0)\0"s));
}

// rcssserver answers a datagram without its NUL with a warning first, then the command's
// reply; and a reply that came after its command timed out arrives before the next one's.
TEST(TrainerClientTest, RepliesAreMatchedToTheirCommands) {
  ScriptedServer server({kInit,
                         {{"(warning message_not_null_terminated)", "(ok change_mode)",
                           "(see_global 0 ((b) 0 0 0 0))", "(ok move)"}},
                         {{"(ok move)", "(ok recover)"}}});
  absl::StatusOr<std::unique_ptr<TrainerClient>> t =
      TrainerClient::Connect("127.0.0.1", server.port(), 15, 5000);
  ASSERT_TRUE(t.ok()) << t.status();
  absl::StatusOr<protocol::ServerMessage> move = (*t)->Send("(move (ball) 1 2)");
  ASSERT_TRUE(move.ok()) << move.status();
  const auto* r = std::get_if<protocol::Reply>(&*move);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->kind, protocol::Reply::Kind::kOk);
  EXPECT_EQ(r->text, "move");
  absl::StatusOr<protocol::ServerMessage> recover = (*t)->Send("(recover)");
  ASSERT_TRUE(recover.ok()) << recover.status();
  EXPECT_EQ(std::get<protocol::Reply>(*recover).text, "recover");
}

TEST(TrainerClientTest, ErrorsAndWarningsAreTheCommandsFailureWithTheServersReason) {
  ScriptedServer server({kInit,
                         {{"(error illegal_object_form)"}},
                         {{"(warning message_not_null_terminated)", "(warning no_team_found)"}},
                         {{"(ok eye on)"}}});
  absl::StatusOr<std::unique_ptr<TrainerClient>> t =
      TrainerClient::Connect("127.0.0.1", server.port(), 15, 5000);
  ASSERT_TRUE(t.ok()) << t.status();
  absl::StatusOr<protocol::ServerMessage> bad = (*t)->Send("(move (ball) 1 2)");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("illegal_object_form"));
  absl::StatusOr<protocol::ServerMessage> warned = (*t)->Send("(change_mode play_on)");
  EXPECT_EQ(warned.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(warned.status().message(), HasSubstr("no_team_found"));
  // The client is still in step: the next command gets its own reply.
  absl::StatusOr<protocol::ServerMessage> eye = (*t)->Send("(eye on)");
  ASSERT_TRUE(eye.ok()) << eye.status();
  EXPECT_EQ(std::get<protocol::Reply>(*eye).text, "eye on");
}

// rcssserver's trainer port executes only the first command of a datagram: a text of two
// goes out as two datagrams, the second only after the first's reply, and (done) alone
// waits for nothing. The kick-off's (recover) and change_mode were one datagram, and on
// rcssserver the trainer then waited 5 s for an (ok change_mode) that never came.
TEST(TrainerClientTest, EachCommandGoesInADatagramOfItsOwnAfterThePreviousReply) {
  ScriptedServer server({kInit, {{"(ok recover)"}}, {{"(ok change_mode)"}}, {{}}, {{}}});
  absl::StatusOr<std::unique_ptr<TrainerClient>> t =
      TrainerClient::Connect("127.0.0.1", server.port(), 15, 5000);
  ASSERT_TRUE(t.ok()) << t.status();
  absl::StatusOr<protocol::ServerMessage> r = (*t)->Send("(recover)(change_mode play_on) (done)");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(std::get<protocol::Reply>(*r).text, "change_mode");
  t->reset();  // says (bye)
  for (int i = 0; i < 500 && server.received().size() < 5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  using namespace std::string_literals;
  EXPECT_THAT(server.received(), ElementsAre("(init (version 15))\0"s, "(recover)\0"s,
                                             "(change_mode play_on)\0"s, "(done)\0"s, "(bye)\0"s));
}

TEST(TrainerClientTest, CommandTextsAreTheTopLevelCommands) {
  EXPECT_THAT(TrainerClient::CommandTexts("(move (ball) 0 0) (look)"),
              ElementsAre("(move (ball) 0 0)", "(look)"));
  EXPECT_THAT(TrainerClient::CommandTexts(""), ElementsAre());
}

TEST(TrainerClientTest, CommandNamesAreTheTopLevelHeads) {
  EXPECT_THAT(TrainerClient::CommandNames("(move (ball) 0 0)(look)"), ElementsAre("move", "look"));
  EXPECT_THAT(TrainerClient::CommandNames("(change_mode play_on)"), ElementsAre("change_mode"));
  EXPECT_THAT(TrainerClient::CommandNames("(eye on) (done)"), ElementsAre("eye", "done"));
  EXPECT_THAT(TrainerClient::CommandNames(""), ElementsAre());
}

}  // namespace
}  // namespace mural::agent
