// The Soccer Server text codec (sim/protocol/codec.h): lossless round trips of everything
// the real server sent in the shared reference trace, sense_body field presence by client
// version (facts sheet §5), and the errors of the client-side parsers.
//
// The trace is the repository's copy of the reference recording,
// tests/sim/testdata/traces-v15-noise-off.txt, relative to the source directory (ctest
// runs the tests there).
#include "sim/protocol/codec.h"

#include <fstream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/protocol/messages.h"
#include "tests/common/status_matchers.h"
#include "tests/sim/reference_trace.h"

namespace mural::protocol {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::SizeIs;
using ::testing::StartsWith;

// The trace's non-empty lines.
::testing::AssertionResult ReadTrace(std::vector<std::string>* lines) {
  std::string text;
  if (::testing::AssertionResult r = mural::testing::ReadReferenceTrace(&text); !r) return r;
  for (absl::string_view l : absl::StrSplit(text, '\n')) {
    l = absl::StripTrailingAsciiWhitespace(l);
    if (!l.empty()) lines->emplace_back(l);
  }
  return ::testing::AssertionSuccess();
}

// --- Round trips of the reference trace --------------------------------------------------------

TEST(CodecTraceTest, EveryP0MessageRoundTrips) {
  std::vector<std::string> lines;
  ASSERT_TRUE(ReadTrace(&lines));
  int sees = 0, sense_bodies = 0;
  for (const std::string& line : lines) {
    absl::string_view text = line;
    if (!absl::ConsumePrefix(&text, "p0 ")) continue;
    absl::StatusOr<ServerMessage> m = ParseServerMessage(text);
    ASSERT_TRUE(m.ok()) << m.status() << "\n  " << text;
    sees += std::holds_alternative<See>(*m);
    sense_bodies += std::holds_alternative<SenseBody>(*m);
    EXPECT_EQ(FormatServerMessage(*m, 15), text);
  }
  // Counted in the file: 272 cycles, each with one sense_body; 179 see lines.
  EXPECT_EQ(sense_bodies, 272);
  EXPECT_EQ(sees, 179);
}

TEST(CodecTraceTest, EveryLookRoundTrips) {
  std::vector<std::string> lines;
  ASSERT_TRUE(ReadTrace(&lines));
  int looks = 0;
  for (const std::string& line : lines) {
    absl::string_view text = line;
    if (!absl::ConsumePrefix(&text, "look ")) continue;
    absl::StatusOr<ServerMessage> m = ParseServerMessage(text);
    ASSERT_TRUE(m.ok()) << m.status() << "\n  " << text;
    const auto* view = std::get_if<GlobalView>(&*m);
    ASSERT_NE(view, nullptr) << text;
    EXPECT_TRUE(view->look);
    // Two goals, the ball and the three players.
    EXPECT_THAT(view->objects, SizeIs(6)) << text;
    EXPECT_EQ(FormatServerMessage(*m, 15), text);
    EXPECT_EQ(FormatGlobalView(*view), text);
    ++looks;
  }
  // 272 cycles plus one look before the first cycle of each of the 14 scenarios.
  EXPECT_EQ(looks, 286);
}

TEST(CodecTraceTest, EveryRecordedCommandParsesAndFormatsBack) {
  std::vector<std::string> lines;
  ASSERT_TRUE(ReadTrace(&lines));
  int with_commands = 0;
  for (const std::string& line : lines) {
    absl::string_view text = line;
    if (!absl::ConsumePrefix(&text, "cycle ")) continue;
    const size_t at = text.find(" cmds ");
    ASSERT_NE(at, absl::string_view::npos) << line;
    text = text.substr(at + 6);
    if (text == "-") continue;
    absl::StatusOr<std::vector<PlayerCommand>> cmds = ParsePlayerCommands(text);
    ASSERT_TRUE(cmds.ok()) << cmds.status() << "\n  " << text;
    std::vector<std::string> back;
    for (const PlayerCommand& c : *cmds) back.push_back(FormatPlayerCommand(c));
    EXPECT_EQ(absl::StrJoin(back, " "), text);
    ++with_commands;
  }
  EXPECT_EQ(with_commands, 272 - 81);  // 81 cycles list "-"
}

TEST(CodecTraceTest, EverySetupMoveParses) {
  std::vector<std::string> lines;
  ASSERT_TRUE(ReadTrace(&lines));
  int moves = 0;
  for (const std::string& line : lines) {
    absl::string_view text = line;
    if (!absl::ConsumePrefix(&text, "# setup ")) continue;
    absl::StatusOr<std::vector<TrainerCommand>> cmds = ParseTrainerCommands(text);
    ASSERT_TRUE(cmds.ok()) << cmds.status() << "\n  " << text;
    ASSERT_THAT(*cmds, SizeIs(1));
    const TrainerCommand::Kind k = (*cmds)[0].kind;
    EXPECT_TRUE(k == TrainerCommand::Kind::kMoveBall || k == TrainerCommand::Kind::kMovePlayer);
    ++moves;
  }
  EXPECT_EQ(moves, 14 * 4);  // four moves per scenario
}

TEST(CodecTraceTest, FirstSeeOfTheTraceParsesToTheRightObjects) {
  // `(see 3 ((f c) 9.4 0 -0.188 0) ((f r t) 70.8 -29) ...  ((b) 49.4 37) ((l r) 62.2 90))`
  absl::StatusOr<ServerMessage> m = ParseServerMessage(
      "(see 3 ((f c) 9.4 0 -0.188 0) ((f r t) 70.8 -29) ((b) 49.4 37) ((p \"Opp\") 33.1 -15) "
      "((p \"Ref\" 2 goalie) 5 10 -0 0.1 90 -90) ((F) 1.3 180) ((l r) 62.2 90))");
  ASSERT_THAT(m, IsOk());
  const See& see = std::get<See>(*m);
  EXPECT_EQ(see.time, 3);
  ASSERT_THAT(see.objects, SizeIs(7));
  const SeenObject& fc = see.objects[0];
  EXPECT_EQ(fc.name.kind, ObjectName::Kind::kFlag);
  EXPECT_EQ(fc.name.id, "c");
  EXPECT_EQ(*fc.dist, 9.4);
  EXPECT_EQ(fc.dir, 0);
  EXPECT_EQ(*fc.dist_chg, -0.188);
  EXPECT_EQ(*fc.dir_chg, 0);
  EXPECT_EQ(see.objects[1].name.id, "r t");
  EXPECT_FALSE(see.objects[1].dist_chg.has_value());
  EXPECT_EQ(see.objects[2].name.kind, ObjectName::Kind::kBall);
  EXPECT_EQ(see.objects[3].name.team, "Opp");
  EXPECT_EQ(see.objects[3].name.unum, 0);
  const SeenObject& mate = see.objects[4];
  EXPECT_EQ(mate.name.unum, 2);
  EXPECT_TRUE(mate.name.goalie);
  EXPECT_TRUE(std::signbit(*mate.dist_chg));  // "-0" is kept as negative zero
  EXPECT_EQ(*mate.body_dir, 90);
  EXPECT_EQ(*mate.head_dir, -90);
  EXPECT_EQ(see.objects[5].name.kind, ObjectName::Kind::kCloseFlag);
  EXPECT_EQ(see.objects[6].name.kind, ObjectName::Kind::kLine);
  EXPECT_EQ(see.objects[6].name.id, "r");
  EXPECT_EQ(FormatSee(see, 15),
            "(see 3 ((f c) 9.4 0 -0.188 0) ((f r t) 70.8 -29) ((b) 49.4 37) ((p \"Opp\") 33.1 -15) "
            "((p \"Ref\" 2 goalie) 5 10 -0 0.1 90 -90) ((F) 1.3 180) ((l r) 62.2 90))");
}

TEST(CodecTest, NumbersPrintLikeTheServer) {
  // %g: 6 significant digits, "-0" for negative zero.
  EXPECT_EQ(FormatNumber(-0.0), "-0");
  EXPECT_EQ(FormatNumber(0.0), "0");
  EXPECT_EQ(FormatNumber(-6.6496), "-6.6496");
  EXPECT_EQ(FormatNumber(5.8783e-18), "5.8783e-18");
  EXPECT_EQ(FormatNumber(2.4337607142857), "2.43376");
  EXPECT_EQ(FormatNumber(130555), "130555");
}

// --- sense_body by version (facts §5) ------------------------------------------------------------

SenseBody ExampleSenseBody() {
  SenseBody sb;
  sb.time = 3;
  sb.stamina = 7945;
  sb.effort = 1;
  sb.capacity = 130555;
  sb.speed = 0.24;
  sb.speed_dir = 0;
  sb.head_angle = 0;
  // Distinct counters so that their positions show.
  sb.kick = 1;
  sb.dash = 2;
  sb.turn = 3;
  sb.say = 4;
  sb.turn_neck = 5;
  sb.catch_count = 6;
  sb.move = 7;
  sb.change_view = 8;
  sb.change_focus = 9;
  return sb;
}

constexpr char kV7[] =
    "(sense_body 3 (view_mode high normal) (stamina 7945 1) (speed 0.24 0) (head_angle 0) "
    "(kick 1) (dash 2) (turn 3) (say 4) (turn_neck 5) (catch 6) (move 7) (change_view 8)";
constexpr char kArmFocusTackle[] =
    " (arm (movable 0) (expires 0) (target 0 0) (count 0)) (focus (target none) (count 0)) "
    "(tackle (expires 0) (count 0))";

TEST(SenseBodyFormatTest, Version7EndsAtChangeViewWithTwoStaminaValues) {
  EXPECT_EQ(FormatSenseBody(ExampleSenseBody(), 7), std::string(kV7) + ")");
}

TEST(SenseBodyFormatTest, Version8AddsArmFocusTackle) {
  EXPECT_EQ(FormatSenseBody(ExampleSenseBody(), 8), std::string(kV7) + kArmFocusTackle + ")");
}

TEST(SenseBodyFormatTest, Version12AddsCollision) {
  EXPECT_EQ(FormatSenseBody(ExampleSenseBody(), 12),
            std::string(kV7) + kArmFocusTackle + " (collision none))");
}

TEST(SenseBodyFormatTest, Version13AddsCapacity) {
  const std::string v13 =
      "(sense_body 3 (view_mode high normal) (stamina 7945 1 130555) (speed 0.24 0) "
      "(head_angle 0) (kick 1) (dash 2) (turn 3) (say 4) (turn_neck 5) (catch 6) (move 7) "
      "(change_view 8)" +
      std::string(kArmFocusTackle) + " (collision none))";
  EXPECT_EQ(FormatSenseBody(ExampleSenseBody(), 13), v13);
}

TEST(SenseBodyFormatTest, Version14AddsFoul) {
  const std::string v14 =
      "(sense_body 3 (view_mode high normal) (stamina 7945 1 130555) (speed 0.24 0) "
      "(head_angle 0) (kick 1) (dash 2) (turn 3) (say 4) (turn_neck 5) (catch 6) (move 7) "
      "(change_view 8)" +
      std::string(kArmFocusTackle) + " (collision none) (foul (charged 0) (card none)))";
  EXPECT_EQ(FormatSenseBody(ExampleSenseBody(), 14), v14);
  // The reference trace's v15 lines have exactly the v14 field set.
  EXPECT_EQ(FormatSenseBody(ExampleSenseBody(), 15), v14);
}

TEST(SenseBodyFormatTest, Version18AddsFocusPoint) {
  const std::string v18 =
      "(sense_body 3 (view_mode high normal) (stamina 7945 1 130555) (speed 0.24 0) "
      "(head_angle 0) (kick 1) (dash 2) (turn 3) (say 4) (turn_neck 5) (catch 6) (move 7) "
      "(change_view 8)" +
      std::string(kArmFocusTackle) +
      " (collision none) (foul (charged 0) (card none)) (focus_point 0 0))";
  EXPECT_EQ(FormatSenseBody(ExampleSenseBody(), 18), v18);
}

TEST(SenseBodyFormatTest, Version19AddsChangeFocusCount) {
  // facts §5 "sense_body v19": change_focus right after change_view.
  const std::string v19 =
      "(sense_body 3 (view_mode high normal) (stamina 7945 1 130555) (speed 0.24 0) "
      "(head_angle 0) (kick 1) (dash 2) (turn 3) (say 4) (turn_neck 5) (catch 6) (move 7) "
      "(change_view 8) (change_focus 9)" +
      std::string(kArmFocusTackle) +
      " (collision none) (foul (charged 0) (card none)) (focus_point 0 0))";
  EXPECT_EQ(FormatSenseBody(ExampleSenseBody(), 19), v19);
}

TEST(SenseBodyFormatTest, NonDefaultFieldsRoundTrip) {
  const std::string text =
      "(sense_body 88 (view_mode low wide) (stamina 2311.5 0.85 100 ) (speed 0.37 -45) "
      "(head_angle -29) (kick 1) (dash 2) (turn 3) (say 4) (turn_neck 5) (catch 6) (move 7) "
      "(change_view 8) (change_focus 9) (arm (movable 2) (expires 7) (target 12.5 -30) "
      "(count 1)) (focus (target l 3) (count 2)) (tackle (expires 4) (count 5)) "
      "(collision (ball)) (foul (charged 1) (card yellow)) (focus_point 10 -20))";
  absl::StatusOr<ServerMessage> m = ParseServerMessage(text);
  ASSERT_THAT(m, IsOk());
  const SenseBody& sb = std::get<SenseBody>(*m);
  EXPECT_EQ(sb.view_quality, ViewQuality::kLow);
  EXPECT_EQ(sb.view_width, ViewWidth::kWide);
  EXPECT_EQ(sb.stamina, 2311.5);
  EXPECT_EQ(sb.effort, 0.85);
  EXPECT_EQ(sb.arm.target_dist, 12.5);
  EXPECT_EQ(sb.focus.side, "l");
  EXPECT_EQ(sb.focus.unum, 3);
  EXPECT_EQ(sb.foul.card, "yellow");
  EXPECT_TRUE(sb.collision_ball);
  EXPECT_FALSE(sb.collision_player);
  // The same text without the stray space in the stamina field.
  std::string expected = text;
  expected.replace(expected.find("100 )"), 5, "100)");
  EXPECT_EQ(FormatSenseBody(sb, 19), expected);
}

// A number that is there but is not one is a malformed message, not a 0 (the real server
// never sends one; a client that reads it as 0 would believe its stamina is gone). Values
// that are not there stay 0: older versions send fewer of them.
TEST(SenseBodyParseTest, AMalformedNumberIsAnErrorNotAZero) {
  const std::string head = "(sense_body 3 (view_mode high normal) ";
  for (const char* field :
       {"(stamina abc 1 130555))", "(stamina 7945 1e400))", "(speed 0.24 north))", "(kick 1.5))",
        "(dash x))", "(arm (movable 0) (expires 0) (target 0 west) (count 0)))",
        "(focus (target l 3) (count lots)))", "(tackle (expires -) (count 0)))",
        "(foul (charged yes) (card none)))", "(focus_point 10 far))"}) {
    EXPECT_THAT(ParseServerMessage(head + field),
                StatusIs(absl::StatusCode::kInvalidArgument,
                         StartsWith("illegal_command_form: sense_body field")))
        << field;
  }
  absl::StatusOr<ServerMessage> v7 = ParseServerMessage(head + "(stamina 7945 1))");
  ASSERT_THAT(v7, IsOk());
  EXPECT_EQ(std::get<SenseBody>(*v7).capacity, 0);
}

TEST(GlobalViewParseTest, APlayerWhoseNumberIsNotANumberIsAnError) {
  EXPECT_TRUE(ParseServerMessage("(ok look 5 ((p \"MuRAL\" 2) 1 2 0 0 0 0))").ok());
  EXPECT_THAT(
      ParseServerMessage("(ok look 5 ((p \"MuRAL\" two) 1 2 0 0 0 0))"),
      StatusIs(absl::StatusCode::kInvalidArgument, "illegal_command_form: look player number"));
}

// --- Player commands ---------------------------------------------------------------------------

TEST(ParsePlayerCommandsTest, TwoCommandsInOneMessage) {
  absl::StatusOr<std::vector<PlayerCommand>> c = ParsePlayerCommands("(dash 100)(turn 30)");
  ASSERT_THAT(c, IsOk());
  ASSERT_THAT(*c, SizeIs(2));
  EXPECT_EQ((*c)[0].kind, PlayerCommand::Kind::kDash);
  EXPECT_EQ((*c)[0].a, 100);
  EXPECT_FALSE((*c)[0].has_b);
  EXPECT_EQ((*c)[1].kind, PlayerCommand::Kind::kTurn);
  EXPECT_EQ((*c)[1].a, 30);
}

TEST(ParsePlayerCommandsTest, DashWithDirection) {
  absl::StatusOr<std::vector<PlayerCommand>> c = ParsePlayerCommands("(dash 100 -90)");
  ASSERT_THAT(c, IsOk());
  EXPECT_TRUE((*c)[0].has_b);
  EXPECT_EQ((*c)[0].b, -90);
  EXPECT_EQ(FormatPlayerCommand((*c)[0]), "(dash 100 -90)");
}

// A client's numbers go out in the fewest digits that read back as the same double, so the
// server runs the command the agent computed (the server's own 6 significant digits moved
// kicks and placements by micrometres, and a UDP trial ended a cycle off now and then).
TEST(ParsePlayerCommandsTest, CommandNumbersReadBackAsTheSameDoubles) {
  PlayerCommand kick;
  kick.kind = PlayerCommand::Kind::kKick;
  kick.a = 33.123456789012345;
  kick.b = -12.000000000000002;
  const std::string text = FormatPlayerCommand(kick);
  EXPECT_EQ(text, "(kick 33.123456789012344 -12.000000000000002)");  // shortest round trip
  absl::StatusOr<std::vector<PlayerCommand>> back = ParsePlayerCommands(text);
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ((*back)[0].a, kick.a);
  EXPECT_EQ((*back)[0].b, kick.b);
  TrainerCommand move;
  move.kind = TrainerCommand::Kind::kMovePlayer;
  move.team = "MuRAL";
  move.unum = 2;
  move.x = -10.123456789;
  move.y = 1.0 / 3;
  EXPECT_EQ(FormatTrainerCommand(move), "(move (player MuRAL 2) -10.123456789 0.3333333333333333)");
}

TEST(ParsePlayerCommandsTest, ChangeView) {
  absl::StatusOr<std::vector<PlayerCommand>> c = ParsePlayerCommands("(change_view wide low)");
  ASSERT_THAT(c, IsOk());
  ASSERT_THAT(*c, SizeIs(1));
  EXPECT_EQ((*c)[0].kind, PlayerCommand::Kind::kChangeView);
  EXPECT_EQ((*c)[0].width, ViewWidth::kWide);
  ASSERT_TRUE((*c)[0].quality.has_value());
  EXPECT_EQ(*(*c)[0].quality, ViewQuality::kLow);
  EXPECT_EQ(FormatPlayerCommand((*c)[0]), "(change_view wide low)");
  // Quality is optional.
  c = ParsePlayerCommands("(change_view narrow)");
  ASSERT_THAT(c, IsOk());
  EXPECT_EQ((*c)[0].width, ViewWidth::kNarrow);
  EXPECT_FALSE((*c)[0].quality.has_value());
}

TEST(ParsePlayerCommandsTest, Kick) {
  absl::StatusOr<std::vector<PlayerCommand>> c = ParsePlayerCommands("(kick 50 -30)");
  ASSERT_THAT(c, IsOk());
  ASSERT_THAT(*c, SizeIs(1));
  EXPECT_EQ((*c)[0].kind, PlayerCommand::Kind::kKick);
  EXPECT_EQ((*c)[0].a, 50);
  EXPECT_EQ((*c)[0].b, -30);
  EXPECT_EQ(FormatPlayerCommand((*c)[0]), "(kick 50 -30)");
}

TEST(ParsePlayerCommandsTest, NulTerminatedMessageIsAccepted) {
  // Clients send NUL-terminated datagrams (facts §5): whatever follows the NUL is ignored.
  const std::string text("(turn_neck 30)\0junk", 19);
  absl::StatusOr<std::vector<PlayerCommand>> c = ParsePlayerCommands(text);
  ASSERT_THAT(c, IsOk());
  ASSERT_THAT(*c, SizeIs(1));
  EXPECT_EQ((*c)[0].kind, PlayerCommand::Kind::kTurnNeck);
}

struct BadCommand {
  const char* name;
  std::string text;
  const char* error_prefix;
};

class BadPlayerCommandTest : public ::testing::TestWithParam<BadCommand> {};

TEST_P(BadPlayerCommandTest, IsRejectedWithTheServersReason) {
  EXPECT_THAT(ParsePlayerCommands(GetParam().text),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith(GetParam().error_prefix)))
      << GetParam().text;
}

INSTANTIATE_TEST_SUITE_P(
    Errors, BadPlayerCommandTest,
    ::testing::Values(
        BadCommand{"GarbageBytes", std::string("\x01\x02\xff\xfe", 4), "illegal_command_form"},
        BadCommand{"HighBitInsideAList", "(dash \xc3\xa9)", "illegal_command_form"},
        BadCommand{"MissingCloseParen", "(dash 100", "illegal_command_form"},
        BadCommand{"ExtraCloseParen", "(dash 100))", "illegal_command_form"},
        BadCommand{"BareAtom", "dash 100", "illegal_command_form"},
        BadCommand{"DashWithoutArgument", "(dash)", "illegal_command_form"},
        BadCommand{"DashWithWord", "(dash abc)", "illegal_command_form"},
        BadCommand{"DashWithThreeArguments", "(dash 1 2 3)", "illegal_command_form"},
        BadCommand{"KickWithOneArgument", "(kick 50)", "illegal_command_form"},
        BadCommand{"ChangeViewBadWidth", "(change_view huge)", "illegal_command_form"},
        BadCommand{"UnknownCommand", "(frobnicate 1)", "unknown_command"},
        BadCommand{"UnknownAfterAGoodOne", "(dash 100)(frobnicate 1)", "unknown_command"},
        BadCommand{"HundredNestedParens",
                   std::string(100, '(') + "dash 100" + std::string(100, ')'),
                   "illegal_command_form"},
        BadCommand{"EmptyString", "", "illegal_command_form"},
        BadCommand{"OnlySpaces", "   ", "illegal_command_form"},
        BadCommand{"EmptyList", "()", "illegal_command_form"},
        BadCommand{"UnterminatedString", "(say \"hello)", "illegal_command_form"},
        BadCommand{"NonFiniteNumber", "(dash inf)", "illegal_command_form"}),
    [](const ::testing::TestParamInfo<BadCommand>& info) { return info.param.name; });

// --- Init ---------------------------------------------------------------------------------------

TEST(ParseClientInitTest, PlayerInit) {
  absl::StatusOr<ClientInit> i = ParseClientInit("(init Ref (version 15))");
  ASSERT_THAT(i, IsOk());
  EXPECT_FALSE(i->reconnect);
  EXPECT_EQ(i->team, "Ref");
  EXPECT_EQ(i->version, 15);
  EXPECT_FALSE(i->goalie);
}

TEST(ParseClientInitTest, GoalieInit) {
  absl::StatusOr<ClientInit> i = ParseClientInit("(init Ref (version 8) (goalie))");
  ASSERT_THAT(i, IsOk());
  EXPECT_EQ(i->team, "Ref");
  EXPECT_EQ(i->version, 8);
  EXPECT_TRUE(i->goalie);
}

TEST(ParseClientInitTest, Reconnect) {
  absl::StatusOr<ClientInit> i = ParseClientInit("(reconnect Ref 3)");
  ASSERT_THAT(i, IsOk());
  EXPECT_TRUE(i->reconnect);
  EXPECT_EQ(i->team, "Ref");
  EXPECT_EQ(i->unum, 3);
}

TEST(ParseClientInitTest, TrainerInitHasNoTeam) {
  absl::StatusOr<ClientInit> i = ParseClientInit("(init (version 15))");
  ASSERT_THAT(i, IsOk());
  EXPECT_EQ(i->team, "");
  EXPECT_EQ(i->version, 15);
  EXPECT_FALSE(i->reconnect);
}

TEST(ParseClientInitTest, NulTerminated) {
  absl::StatusOr<ClientInit> i = ParseClientInit(std::string("(init Ref (version 15))\0", 24));
  ASSERT_THAT(i, IsOk());
  EXPECT_EQ(i->version, 15);
}

TEST(ParseClientInitTest, BadForms) {
  const std::pair<std::string, const char*> cases[] = {
      {"(init Ref (version x))", "illegal_command_form"},
      {"(init Ref (version))", "illegal_command_form"},
      {"(init Ref Other (version 15))", "illegal_command_form"},
      {"(init Ref (version 15) (captain))", "illegal_command_form"},
      {"(init Ref (version 15)", "illegal_command_form"},
      {"(reconnect Ref)", "illegal_command_form"},
      {"(reconnect Ref 3 4)", "illegal_command_form"},
      {"", "illegal_command_form"},
      {"(hello Ref)", "unknown_command"},
  };
  for (const auto& [text, prefix] : cases) {
    EXPECT_THAT(ParseClientInit(text),
                StatusIs(absl::StatusCode::kInvalidArgument, StartsWith(prefix)))
        << text;
  }
}

// --- Trainer commands ---------------------------------------------------------------------------

TrainerCommand OneTrainerCommand(const std::string& text) {
  absl::StatusOr<std::vector<TrainerCommand>> c = ParseTrainerCommands(text);
  EXPECT_TRUE(c.ok()) << c.status() << " for " << text;
  if (!c.ok() || c->size() != 1) {
    ADD_FAILURE() << "expected one command from " << text;
    return TrainerCommand();
  }
  return (*c)[0];
}

TEST(ParseTrainerCommandsTest, MoveBallWithTwoThreeAndFiveNumbers) {
  TrainerCommand c = OneTrainerCommand("(move (ball) 1 -2)");
  EXPECT_EQ(c.kind, TrainerCommand::Kind::kMoveBall);
  EXPECT_EQ(c.x, 1);
  EXPECT_EQ(c.y, -2);
  EXPECT_FALSE(c.angle.has_value());
  EXPECT_FALSE(c.vx.has_value());
  EXPECT_EQ(FormatTrainerCommand(c), "(move (ball) 1 -2)");

  c = OneTrainerCommand("(move (ball) 1 -2 0)");
  ASSERT_TRUE(c.angle.has_value());
  EXPECT_EQ(*c.angle, 0);
  EXPECT_FALSE(c.vx.has_value());

  c = OneTrainerCommand("(move (ball) -1 -1 0 0.5 0.2)");
  ASSERT_TRUE(c.vx.has_value() && c.vy.has_value());
  EXPECT_EQ(*c.vx, 0.5);
  EXPECT_EQ(*c.vy, 0.2);
  EXPECT_EQ(FormatTrainerCommand(c), "(move (ball) -1 -1 0 0.5 0.2)");
}

TEST(ParseTrainerCommandsTest, MovePlayerWithTwoThreeAndFiveNumbers) {
  TrainerCommand c = OneTrainerCommand("(move (player Ref 1) -10 0)");
  EXPECT_EQ(c.kind, TrainerCommand::Kind::kMovePlayer);
  EXPECT_EQ(c.team, "Ref");
  EXPECT_EQ(c.unum, 1);
  EXPECT_EQ(c.x, -10);
  EXPECT_EQ(c.y, 0);
  EXPECT_FALSE(c.angle.has_value());

  c = OneTrainerCommand("(move (player Opp 1) 35 -21 -90)");
  EXPECT_EQ(c.team, "Opp");
  EXPECT_EQ(*c.angle, -90);
  EXPECT_FALSE(c.vx.has_value());

  c = OneTrainerCommand("(move (player Opp 1) 35 -21 -90 0.3 0.1)");
  EXPECT_EQ(*c.vx, 0.3);
  EXPECT_EQ(*c.vy, 0.1);
  EXPECT_EQ(FormatTrainerCommand(c), "(move (player Opp 1) 35 -21 -90 0.3 0.1)");
}

TEST(ParseTrainerCommandsTest, ChangeModeEyeAndOthers) {
  TrainerCommand c = OneTrainerCommand("(change_mode play_on)");
  EXPECT_EQ(c.kind, TrainerCommand::Kind::kChangeMode);
  EXPECT_EQ(c.text, "play_on");
  EXPECT_EQ(FormatTrainerCommand(c), "(change_mode play_on)");

  c = OneTrainerCommand("(eye on)");
  EXPECT_EQ(c.kind, TrainerCommand::Kind::kEye);
  EXPECT_TRUE(c.on);
  c = OneTrainerCommand("(eye off)");
  EXPECT_EQ(c.kind, TrainerCommand::Kind::kEye);
  EXPECT_FALSE(c.on);
  EXPECT_EQ(FormatTrainerCommand(c), "(eye off)");

  absl::StatusOr<std::vector<TrainerCommand>> several =
      ParseTrainerCommands("(recover)(look) (start)");
  ASSERT_THAT(several, IsOk());
  ASSERT_THAT(*several, SizeIs(3));
  EXPECT_EQ((*several)[0].kind, TrainerCommand::Kind::kRecover);
  EXPECT_EQ((*several)[1].kind, TrainerCommand::Kind::kLook);
  EXPECT_EQ((*several)[2].kind, TrainerCommand::Kind::kStart);
}

TEST(ParseTrainerCommandsTest, BadForms) {
  const std::pair<std::string, const char*> cases[] = {
      // Bad objects and bad numbers in a move (facts §6: `(error illegal_object_form)`).
      {"(move (goal l) 1 2)", "illegal_object_form"},
      {"(move (player Ref) 1 2)", "illegal_object_form"},
      {"(move (player Ref one) 1 2)", "illegal_object_form"},
      {"(move ball 1 2)", "illegal_object_form"},
      {"(move (ball) 1 y)", "illegal_object_form"},
      {"(move (ball) 1 2 3 4)", "illegal_object_form"},  // 4 numbers: neither 2, 3 nor 5
      {"(move (ball) 1 2 3 4 5 6)", "illegal_object_form"},
      // Bad forms of known commands.
      {"(move (ball) 1)", "illegal_command_form"},
      {"(change_mode)", "illegal_command_form"},
      {"(eye maybe)", "illegal_command_form"},
      {"(eye)", "illegal_command_form"},
      {"(look now)", "illegal_command_form"},
      {"(look", "illegal_command_form"},
      {"", "illegal_command_form"},
      // Unknown.
      {"(frobnicate)", "unknown_command"},
  };
  for (const auto& [text, prefix] : cases) {
    EXPECT_THAT(ParseTrainerCommands(text),
                StatusIs(absl::StatusCode::kInvalidArgument, StartsWith(prefix)))
        << text;
  }
}

// --- Other server messages -----------------------------------------------------------------------

TEST(ParseServerMessageTest, RepliesAndInit) {
  const char* texts[] = {
      "(init l 1 before_kick_off)",
      "(reconnect r play_on)",
      "(init ok)",
      "(think)",
      "(ok move)",
      "(error illegal_object_form)",
      "(warning message_not_null_terminated)",
      "(ok check_ball 12 in_field)",
      "(hear 12 referee play_on)",
  };
  for (const char* t : texts) {
    absl::StatusOr<ServerMessage> m = ParseServerMessage(t);
    ASSERT_TRUE(m.ok()) << m.status() << " for " << t;
    EXPECT_EQ(FormatServerMessage(*m, 15), t);
  }
  absl::StatusOr<ServerMessage> init = ParseServerMessage("(init r 7 play_on)");
  ASSERT_TRUE(init.ok());
  EXPECT_EQ(std::get<InitReply>(*init).side, Side::kRight);
  EXPECT_EQ(std::get<InitReply>(*init).unum, 7);
}

TEST(ParseServerMessageTest, Errors) {
  EXPECT_THAT(ParseServerMessage("(frob 1)"),
              StatusIs(absl::StatusCode::kInvalidArgument, "unknown_command: frob"));
  const absl::StatusCode kInvalid = absl::StatusCode::kInvalidArgument;
  EXPECT_THAT(ParseServerMessage("(see)"), StatusIs(kInvalid, StartsWith("illegal_command_form")));
  EXPECT_THAT(ParseServerMessage("(see x)"),
              StatusIs(kInvalid, StartsWith("illegal_command_form")));
  EXPECT_THAT(ParseServerMessage("(see 1 ((f c) 1 2 3 4 5))"),  // 5 numbers: no form
              StatusIs(kInvalid, StartsWith("illegal_command_form")));
  EXPECT_THAT(ParseServerMessage("(see 1 ((q) 1 2))"),
              StatusIs(kInvalid, StartsWith("illegal_command_form")));
  EXPECT_THAT(ParseServerMessage("(sense_body)"),
              StatusIs(kInvalid, StartsWith("illegal_command_form")));
  // Text that is no s-expression fails in the reader, with its own words rather than a
  // server reason.
  EXPECT_THAT(ParseServerMessage("(see 1"), StatusIs(kInvalid, "missing ')'"));
  EXPECT_THAT(ParseServerMessage(""), StatusIs(kInvalid, "unexpected end of message"));
}

// --- Robustness (found by tests/fuzz/protocol_parser_fuzzer) -----------------------------------

// The trainer and the world model read server_param, player_param and player_type through
// ParseParamMessage: fields by name, text values unquoted, numbers only when they are.
TEST(ParseParamMessageTest, FieldsByNameAndNumbersOnlyWhereTheyAre) {
  std::optional<ParamMessage> m = ParseParamMessage(
      "(server_param (synch_mode 1)(ball_decay 0.94)(landmark_file "
      "\"~/.rcssserver-landmark.xml\"))");
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->head, "server_param");
  EXPECT_EQ(m->fields.at("synch_mode"), "1");
  EXPECT_EQ(m->Number("ball_decay"), 0.94);
  EXPECT_EQ(m->fields.at("landmark_file"), "~/.rcssserver-landmark.xml");
  EXPECT_EQ(m->Number("landmark_file"), std::nullopt);
  EXPECT_EQ(m->Number("no_such_field"), std::nullopt);
  EXPECT_EQ(ParseParamMessage("(player_type (id 3)(player_decay 0.36))")->Number("id"), 3);
  EXPECT_EQ(ParseParamMessage("(ok move)")->fields.size(), 0u);
  EXPECT_EQ(ParseParamMessage("not a list"), std::nullopt);
  EXPECT_EQ(ParseParamMessage("(server_param (synch_mode 1)"), std::nullopt);
}

TEST(CodecRobustnessTest, OutOfRangeIntegersAreRejected) {
  // SUSPECTED CODEC BUG: integer fields are read as doubles and cast with static_cast<int>
  // without a range check (codec.cc: ParseName's uniform number, ParseSee's time, the Int()
  // helper, the sense_body counters, the trainer move's uniform number). For values outside
  // int that is undefined behaviour (UBSan: "1e+10 is outside the range of representable
  // values of type 'int'"); on x86 it yields INT_MIN. The correct result is a parse error.
  const char* server_messages[] = {
      "(see 1e10)",
      "(see 1 ((p \"T\" 1e20) 1 2))",
      "(sense_body 1e10 (view_mode high normal))",
      "(sense_body 1 (kick 1e300))",
  };
  for (const char* t : server_messages) {
    absl::StatusOr<ServerMessage> m = ParseServerMessage(t);
    EXPECT_THAT(m, StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("illegal_")))
        << t << (m.ok() ? " was accepted as " + FormatServerMessage(*m, 15) : "");
  }
  EXPECT_THAT(ParseClientInit("(reconnect Ref 1e300)"),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("illegal_command_form")));
  EXPECT_THAT(ParseTrainerCommands("(move (player Ref 1e300) 1 2)"),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("illegal_")));
  EXPECT_THAT(ParseTrainerCommands("(change_player_type Ref 1e300 3)"),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("illegal_")));
}

TEST(CodecRobustnessTest, AcceptedMessagesFormatToAFixedPoint) {
  // SUSPECTED CODEC BUG: the parser accepts lists and quoted strings where the formatter
  // can only write plain words, so formatting is not stable: `(f p (x))` becomes `(f p )`
  // (empty word joined in) and then `(f p)`; a focus target `"a b" 3` becomes
  // `(target a b 3)`, then `(target a 0)`; a card `(x)` becomes `(card )`, then
  // `(card none)`. Either rejecting such input or formatting it stably is correct.
  const char* texts[] = {
      "(see 1 ((f p (x)) 1 2))",
      "(see 1 ((f \"a b\" (c)) 1 2))",
      "(sense_body 1 (focus (target \"a b\" 3) (count 0)))",
      "(sense_body 1 (foul (charged 0) (card (x))))",
  };
  for (const char* t : texts) {
    absl::StatusOr<ServerMessage> m = ParseServerMessage(t);
    if (!m.ok()) continue;  // rejecting is fine
    const std::string once = FormatServerMessage(*m, 19);
    absl::StatusOr<ServerMessage> again = ParseServerMessage(once);
    ASSERT_TRUE(again.ok()) << again.status() << " for " << once;
    EXPECT_EQ(FormatServerMessage(*again, 19), once) << "from " << t;
  }
}

}  // namespace
}  // namespace mural::protocol
