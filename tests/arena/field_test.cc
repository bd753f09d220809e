// One suite, both fields: our world in-process, and a real `mural sim serve --synch` process
// over UDP (players on its port, the trainer on port + 1). Each check runs on both.
#include "arena/field.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/mural_process.h"
#include "tests/common/status_matchers.h"

namespace mural::arena {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

enum class Kind { kInProcess, kUdp };
void PrintTo(Kind kind, std::ostream* os) {
  *os << (kind == Kind::kInProcess ? "in-process" : "udp");
}

class FieldTest : public ::testing::TestWithParam<Kind> {
 protected:
  void SetUp() override {
    if (GetParam() == Kind::kInProcess) {
      field_ = InProcessField(5);
      return;
    }
    server_ = std::make_unique<mural::testing::SimServer>(
        std::vector<std::string>{"--synch", "--seed", "5"});
    ASSERT_TRUE(server_->ok());
    absl::StatusOr<std::unique_ptr<Field>> field = UdpField("127.0.0.1", server_->player_port);
    ASSERT_THAT(field, IsOk());
    field_ = *std::move(field);
  }

  // The truth about one player; fails the test when the look does not show it.
  Truth::Player Seen(const Truth& t, const std::string& team, int unum) {
    auto it = t.players.find({team, unum});
    EXPECT_NE(it, t.players.end()) << team << " " << unum;
    return it == t.players.end() ? Truth::Player() : it->second;
  }

  std::unique_ptr<mural::testing::SimServer> server_;  // outlives the field's connections
  std::unique_ptr<Field> field_;
};

TEST_P(FieldTest, PlayersArePooledPerTeamAndConnectedOnFirstUse) {
  absl::StatusOr<Field::Player> first = field_->GetPlayer("Ref", 0);
  ASSERT_THAT(first, IsOk());
  absl::StatusOr<Field::Player> again = field_->GetPlayer("Ref", 0);
  ASSERT_THAT(again, IsOk());
  EXPECT_EQ(again->connection, first->connection);
  EXPECT_EQ(first->team, "Ref");
  EXPECT_EQ(first->unum, 1);
  // Index 2 connects the players before it too.
  absl::StatusOr<Field::Player> third = field_->GetPlayer("Ref", 2);
  ASSERT_THAT(third, IsOk());
  EXPECT_EQ(third->unum, 3);
  absl::StatusOr<Field::Player> opponent = field_->GetPlayer("Opp", 0);
  ASSERT_THAT(opponent, IsOk());
  EXPECT_EQ(opponent->team, "Opp");
  EXPECT_EQ(opponent->unum, 1);
  EXPECT_NE(opponent->connection, first->connection);
}

TEST_P(FieldTest, TheTrainerPlacesAndTheLookTellsTheTruth) {
  ASSERT_TRUE(field_->GetPlayer("Ref", 0).ok());
  // A body of 270 degrees goes out as -90: the trainer's move bounds angles to [-180, 180].
  ASSERT_TRUE(field_->MovePlayer("Ref", 1, Vec2(-10, 5), 270).ok());
  ASSERT_TRUE(field_->MoveBall(Vec2(3, 4), Vec2(0.5, 0)).ok());
  absl::StatusOr<Truth> t = field_->Look();
  ASSERT_THAT(t, IsOk());
  const Truth::Player me = Seen(*t, "Ref", 1);
  EXPECT_NEAR(me.pos.x(), -10, 0.01);
  EXPECT_NEAR(me.pos.y(), 5, 0.01);
  EXPECT_NEAR(me.body, -kPi / 2, 0.01);
  EXPECT_NEAR(t->ball_pos.x(), 3, 0.01);
  EXPECT_NEAR(t->ball_pos.y(), 4, 0.01);
  EXPECT_NEAR(t->ball_vel.x(), 0.5, 0.01);
  EXPECT_NEAR(t->ball_vel.y(), 0, 0.01);
}

TEST_P(FieldTest, ParkAllPutsEveryPooledPlayerOffThePitchApart) {
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(field_->GetPlayer("Ref", i).ok());
  ASSERT_TRUE(field_->GetPlayer("Opp", 0).ok());
  ASSERT_TRUE(field_->MovePlayer("Ref", 2, Vec2(0, 0), 0).ok());
  ASSERT_TRUE(field_->ParkAll().ok());
  absl::StatusOr<Truth> t = field_->Look();
  ASSERT_THAT(t, IsOk());
  const Truth::Player r1 = Seen(*t, "Ref", 1), r2 = Seen(*t, "Ref", 2), o1 = Seen(*t, "Opp", 1);
  // The first team to connect parks above the pitch (y < -34), the other below it.
  EXPECT_LT(r1.pos.y(), -34);
  EXPECT_LT(r2.pos.y(), -34);
  EXPECT_GT(o1.pos.y(), 34);
  EXPECT_GT((r1.pos - r2.pos).norm(), 2.0);  // no two parked players touch
}

TEST_P(FieldTest, ACommandTheServerRefusesIsItsError) {
  ASSERT_TRUE(field_->GetPlayer("Ref", 0).ok());
  EXPECT_THAT(field_->MovePlayer("Ref", 7, Vec2(0, 0), 0),  // no player 7
              StatusIs(absl::StatusCode::kInvalidArgument, "server: illegal_object_form"));
  // The field goes on working.
  EXPECT_THAT(field_->MovePlayer("Ref", 1, Vec2(1, 1), 0), IsOk());
}

// An active player reads and answers each cycle itself; an idle pooled one is answered for
// (over UDP synch mode would otherwise wait for it). Each finished cycle is one clock tick.
TEST_P(FieldTest, EachFinishedCycleIsOneTickWhileIdlePlayersWait) {
  absl::StatusOr<Field::Player> active = field_->GetPlayer("Ref", 0);
  ASSERT_THAT(active, IsOk());
  ASSERT_TRUE(field_->GetPlayer("Ref", 1).ok());  // idle all along
  ASSERT_TRUE(field_->PlayOn().ok());
  std::vector<int> times;
  for (int cycle = 0; cycle < 4; ++cycle) {
    ASSERT_TRUE(active->connection->Receive().ok());
    absl::StatusOr<Truth> t = field_->Look();
    ASSERT_THAT(t, IsOk());
    times.push_back(t->time);
    ASSERT_TRUE(active->connection->Send({}).ok());
    ASSERT_TRUE(field_->FinishCycle({active->connection}).ok());
  }
  for (size_t i = 1; i < times.size(); ++i) EXPECT_EQ(times[i], times[i - 1] + 1) << i;
}

TEST_P(FieldTest, OnlyTheInProcessFieldOffersItsWorld) {
  EXPECT_EQ(field_->world() != nullptr, GetParam() == Kind::kInProcess);
}

INSTANTIATE_TEST_SUITE_P(BothFields, FieldTest, ::testing::Values(Kind::kInProcess, Kind::kUdp),
                         [](const ::testing::TestParamInfo<Kind>& info) {
                           return info.param == Kind::kInProcess ? "InProcess" : "Udp";
                         });

TEST(UdpFieldTest, ATrainerPortThatNeverAnswersIsAnError) {
  // Our own socket is the "trainer port": bound, so nothing else takes it, and silent.
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const int trainer_port = ntohs(addr.sin_port);
  absl::StatusOr<std::unique_ptr<Field>> field = UdpField("127.0.0.1", trainer_port - 1);
  ::close(fd);
  EXPECT_THAT(field, StatusIs(absl::StatusCode::kDeadlineExceeded,
                              HasSubstr("no message from the server")));
}

}  // namespace
}  // namespace mural::arena
