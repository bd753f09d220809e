// The visual sensor (World::See) and its timing (facts sheet §4, client protocol 15, i.e.
// the classic v<18 sensor: cones 45/90/180 degrees, periods 75/150/300 ms).
//
// Expected values are computed by hand from the landmark table (facts §1.1) and the
// formulas of §4.2-§4.4, with noise off. Reminders:
//   dir  = angle of the object relative to body + neck, degrees, clockwise positive
//          (y positive = "bottom", so +y is to the right of a player facing +x), rounded;
//   dist = round(exp(round(ln(d + 1e-10) / q) * q), 0.1), q = 0.01 (landmarks) or 0.1 (ball,
//          players);
//   an object is fully seen iff |dir| < cone / 2; else, within 3 m, as (F)/(G)/(B)/(P).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/params.h"
#include "sim/protocol/codec.h"
#include "sim/protocol/messages.h"
#include "sim/world.h"

namespace mural::sim {
namespace {

using protocol::ObjectName;
using protocol::SeenObject;
using protocol::ViewQuality;
using protocol::ViewWidth;
using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using ::testing::Not;

ServerParams NoNoise() { return ServerParams::NoiseOff(); }

protocol::PlayerCommand ChangeView(protocol::ViewWidth w, protocol::ViewQuality q) {
  protocol::PlayerCommand c;
  c.kind = protocol::PlayerCommand::Kind::kChangeView;
  c.width = w;
  c.quality = q;
  return c;
}

// "f r t", "g r", "l r", "b", "p", "F", ... for one seen object.
std::string Label(const SeenObject& o) {
  using K = ObjectName::Kind;
  switch (o.name.kind) {
    case K::kFlag:
      return "f " + o.name.id;
    case K::kGoal:
      return "g " + o.name.id;
    case K::kLine:
      return "l " + o.name.id;
    case K::kBall:
      return "b";
    case K::kPlayer:
      return "p";
    case K::kCloseFlag:
      return "F";
    case K::kCloseGoal:
      return "G";
    case K::kCloseBall:
      return "B";
    case K::kClosePlayer:
      return "P";
  }
  return "?";
}

std::vector<std::string> LandmarkLabels(const protocol::See& see) {
  std::vector<std::string> out;
  for (const SeenObject& o : see.objects) {
    if (o.name.kind == ObjectName::Kind::kFlag || o.name.kind == ObjectName::Kind::kGoal) {
      out.push_back(Label(o));
    }
  }
  return out;
}

// The text of one object as the see prints it, e.g. `((f c) 5 0 0 0)`.
std::string Text(const SeenObject& o) {
  protocol::See one;
  one.objects.push_back(o);
  const std::string s = protocol::FormatSee(one, 15);
  return s.substr(7, s.size() - 8);  // drop "(see 0 " and ")"
}

std::optional<SeenObject> Find(const protocol::See& see, const std::string& label) {
  for (const SeenObject& o : see.objects) {
    if (Label(o) == label) return o;
  }
  return std::nullopt;
}

std::vector<SeenObject> FindAll(const protocol::See& see, ObjectName::Kind kind) {
  std::vector<SeenObject> out;
  for (const SeenObject& o : see.objects) {
    if (o.name.kind == kind) out.push_back(o);
  }
  return out;
}

class SensorTest : public ::testing::Test {
 protected:
  void SetUp() override { Make(NoNoise()); }

  // p0 = T 1 (the observer), p1 = T 2, g1 = U 1 (a goalie). Everything except p0 starts
  // far behind p0's default pose (-5, 0) facing 0, out of its view and out of 3 m.
  void Make(const ServerParams& params) {
    world_.emplace(params, /*seed=*/1);
    p0_ = *world_->Connect("T", false, 15);
    p1_ = *world_->Connect("T", false, 15);
    g1_ = *world_->Connect("U", true, 15);
    world_->Trainer(ChangeMode("play_on"));
    world_->Trainer(MoveBall(-40, 0));
    world_->Trainer(MovePlayer("T", 1, -5, 0, 0));
    world_->Trainer(MovePlayer("T", 2, -40, 30, 0));
    world_->Trainer(MovePlayer("U", 1, -40, -30, 0));
  }

  World& w() { return *world_; }
  void Cmd(int id, const protocol::PlayerCommand& c) { ASSERT_TRUE(world_->Command(id, c).ok()); }

  std::optional<World> world_;
  int p0_ = 0, p1_ = 0, g1_ = 0;
};

// --- Which landmarks are seen (facts §4.1, §4.2) -------------------------------------------------

TEST_F(SensorTest, NormalViewAtMinus5FacingZeroExactSee) {
  // Player at (-5, 0), body 0, neck 0, normal view (cone 90: |dir| < 45). Hand-computed
  // angle atan2(dy, dx) and distance sqrt(dx^2 + dy^2) of every landmark; those inside:
  //   (f c)      (0, 0):       d 5,      dir 0      -> 5 (ln 5 = 1.6094 -> 1.61 -> 5.003)
  //   (f r t)    (52.5, -34):  d 66.800, dir -30.60 -> 66.7 (facts §4.3: ln 4.2017 -> 4.20
  //                                                     -> 66.686), -31
  //   (f r b)    (52.5, 34):   66.7, 31
  //   (f g r b)  (52.5, 7.01): d 57.927, dir 6.95   -> ln 4.0591 -> 4.06 -> 57.97 -> 58, 7
  //   (g r)      (52.5, 0):    d 57.5,   dir 0      -> ln 4.0518 -> 4.05 -> 57.40 -> 57.4, 0
  //   (f g r t)  (52.5,-7.01): 58, -7
  //   (f p r b)  (36, 20.16):  d 45.689, dir 26.18  -> ln 3.8219 -> 3.82 -> 45.60 -> 45.6, 26
  //   (f p r c)  (36, 0):      d 41,     dir 0      -> ln 3.7136 -> 3.71 -> 40.85 -> 40.9, 0
  //   (f p r t)  (36,-20.16):  45.6, -26
  //   (f t r 40) (40, -39):    d 59.573, dir -40.91 -> ln 4.0872 -> 4.09 -> 59.74 -> 59.7, -41
  //   (f t r 50) (50, -39):    d 67.417, dir -35.34 -> ln 4.2109 -> 4.21 -> 67.36 -> 67.4, -35
  //   (f b r 40), (f b r 50):  mirrored, +41, +35
  //   (f r 0)    (57.5, 0):    d 62.5,   dir 0      -> ln 4.1352 -> 4.14 -> 62.80 -> 62.8, 0
  //   (f r t 10) (57.5, -10):  d 63.295, dir -9.09  -> ln 4.1478 -> 4.15 -> 63.43 -> 63.4, -9
  //   (f r t 20) (57.5, -20):  d 65.622, dir -17.74 -> ln 4.1839 -> 4.18 -> 65.37 -> 65.4, -18
  //   (f r t 30) (57.5, -30):  d 69.507, dir -25.64 -> ln 4.2414 -> 4.24 -> 69.41 -> 69.4, -26
  //   (f r b 10..30):          mirrored.
  // Excluded, e.g.: (f t r 30) (30, -39) at dir atan2(-39, 35) = -48.09; (f c t) at -81.6.
  // That is 20 landmarks. Only (f c) is nearer than 20 m, so only it carries
  // dist_chg/dir_chg: both objects at rest -> 0 and 0. Lines: the sight (direction 0) hits
  // the right line first at 57.5 m -> ln 4.0518 -> 57.4, angle 90 (facts §4.5 example
  // `((l r) 57.4 90)`). Ball and other players are behind, > 3 m: not reported.
  EXPECT_EQ(protocol::FormatSee(w().See(p0_), 15),
            "(see 0 ((f c) 5 0 0 0) ((f r t) 66.7 -31) ((f r b) 66.7 31) ((f g r b) 58 7) "
            "((g r) 57.4 0) ((f g r t) 58 -7) ((f p r b) 45.6 26) ((f p r c) 40.9 0) "
            "((f p r t) 45.6 -26) ((f t r 40) 59.7 -41) ((f t r 50) 67.4 -35) "
            "((f b r 40) 59.7 41) ((f b r 50) 67.4 35) ((f r 0) 62.8 0) ((f r t 10) 63.4 -9) "
            "((f r t 20) 65.4 -18) ((f r t 30) 69.4 -26) ((f r b 10) 63.4 9) "
            "((f r b 20) 65.4 18) ((f r b 30) 69.4 26) ((l r) 57.4 90))");
}

TEST_F(SensorTest, NarrowViewAtMinus5FacingZero) {
  // Narrow: cone 45, |dir| < 22.5. From the list above: (f c) 0, (f g r b) 6.95, (g r) 0,
  // (f g r t) -6.95, (f p r c) 0, (f r 0) 0, (f r t 10) -9.09, (f r t 20) -17.74,
  // (f r b 10) 9.09, (f r b 20) 17.74 -> 10; (f p r b) at 26.18 and (f r t) at -30.6 are out.
  Cmd(p0_, ChangeView(protocol::ViewWidth::kNarrow, protocol::ViewQuality::kHigh));
  const protocol::See see = w().See(p0_);
  EXPECT_THAT(LandmarkLabels(see),
              ElementsAre("f c", "f g r b", "g r", "f g r t", "f p r c", "f r 0", "f r t 10",
                          "f r t 20", "f r b 10", "f r b 20"));
  EXPECT_FALSE(Find(see, "f r t").has_value());
  EXPECT_EQ(Text(*Find(see, "f r t 20")), "((f r t 20) 65.4 -18)");
}

TEST_F(SensorTest, WideViewAtMinus5FacingZero) {
  // Wide: cone 180, |dir| < 90. The 20 of normal view plus: (f c t) (0, -34) dir -81.63,
  // (f c b) +81.63, (f t 0) (0, -39) dir atan2(-39, 5) = -82.69, (f b 0), (f t r 10)
  // (10, -39) -68.96, (f t r 20) -57.34, (f t r 30) -48.09 and their b mirrors -> 30.
  // (f t l 10) (-10, -39) is at atan2(-39, -5) = -97.3: out.
  Cmd(p0_, ChangeView(protocol::ViewWidth::kWide, protocol::ViewQuality::kHigh));
  const protocol::See see = w().See(p0_);
  EXPECT_THAT(
      LandmarkLabels(see),
      ElementsAre("f c", "f c t", "f c b", "f r t", "f r b", "f g r b", "g r", "f g r t", "f p r b",
                  "f p r c", "f p r t", "f t 0", "f t r 10", "f t r 20", "f t r 30", "f t r 40",
                  "f t r 50", "f b 0", "f b r 10", "f b r 20", "f b r 30", "f b r 40", "f b r 50",
                  "f r 0", "f r t 10", "f r t 20", "f r t 30", "f r b 10", "f r b 20", "f r b 30"));
  // (f t r 20) (20, -39): d = sqrt(25^2 + 39^2) = 46.325 -> ln 3.8357 -> 3.84 -> 46.525 ->
  // 46.5; dir -57.34 -> -57 (facts §1.1 "verified": `(f t r 20) 46.5 -57`). Beyond 40 m: no chg.
  EXPECT_EQ(Text(*Find(see, "f t r 20")), "((f t r 20) 46.5 -57)");
  EXPECT_FALSE(Find(see, "f t l 10").has_value());
}

// A player standing on a flag sees it at distance 0, straight ahead (the zero vector's
// direction is 0), with changes 0 and 0: rcssserver's QuantizeObservation::calcVel gives 0
// for an actual distance of 0, and we printed no changes (issue 28, a held-out scenario).
TEST_F(SensorTest, AFlagThePlayerStandsOnHasZeroChanges) {
  w().Trainer(MovePlayer("T", 1, 0, 0, 0));
  const protocol::See see = w().See(p0_);
  ASSERT_TRUE(Find(see, "f c").has_value());
  EXPECT_EQ(Text(*Find(see, "f c")), "((f c) 0 0 0 0)");
}

TEST_F(SensorTest, NeckTurnsTheViewCone) {
  // Body 45 with neck -45 looks along 0: exactly the normal-view see of body 0 (all dirs
  // are relative to body + neck).
  // A see shows the neck the last step committed (rcssserver's angleNeckCommitted), so
  // the turn shows after the step, at time 1; nothing moves meanwhile.
  const std::string straight = protocol::FormatSee(w().See(p0_), 15);
  w().Trainer(MovePlayer("T", 1, -5, 0, 45));
  Cmd(p0_, TurnNeck(-45));
  w().Step();
  std::string turned = protocol::FormatSee(w().See(p0_), 15);
  ASSERT_EQ(turned.rfind("(see 1 ", 0), 0u) << turned;
  EXPECT_EQ("(see 0 " + turned.substr(7), straight);
}

TEST_F(SensorTest, NormalViewAt10_0FacingDown) {
  // Player at (10, 0), body 90 (facing +y). Angles of the landmarks in view (|dir| < 45):
  //   (f c b) (0, 34):   atan2(34, -10) = 106.39 - 90 = 16.39
  //   (f b 0) (0, 39):   atan2(39, -10) = 104.38 -> 14.38
  //   (f b r 10) (10, 39): 90 -> 0
  //   (f b r 20): -14.38, (f b r 30) (30, 39): atan2(39, 20) = 62.85 -> -27.15,
  //   (f b r 40): atan2(39, 30) = 52.43 -> -37.57, (f b l 10) (-10, 39): +27.15,
  //   (f b l 20): +37.57.  -> 8.  (f b r 50) at -45.73 and (f b l 30) at +45.73 are out;
  //   (f r b) (52.5, 34): atan2(34, 42.5) = 38.66 -> -51.34 out; (f c) at 90 out.
  // Narrow (|dir| < 22.5): (f c b), (f b 0), (f b r 10), (f b r 20) -> 4.
  w().Trainer(MovePlayer("T", 1, 10, 0, 90));
  EXPECT_THAT(LandmarkLabels(w().See(p0_)),
              ElementsAre("f c b", "f b 0", "f b r 10", "f b r 20", "f b r 30", "f b r 40",
                          "f b l 10", "f b l 20"));
  // (f b r 40) (40, 39): d = sqrt(30^2 + 39^2) = 49.204 -> ln 3.8959 -> 3.90 -> 49.402 ->
  // 49.4, dir -37.57 -> -38.
  EXPECT_EQ(Text(*Find(w().See(p0_), "f b r 40")), "((f b r 40) 49.4 -38)");
  Cmd(p0_, ChangeView(protocol::ViewWidth::kNarrow, protocol::ViewQuality::kHigh));
  EXPECT_THAT(LandmarkLabels(w().See(p0_)), ElementsAre("f c b", "f b 0", "f b r 10", "f b r 20"));
}

TEST_F(SensorTest, LowQualityGivesDirectionsOnly) {
  // Low quality (facts §4.1): direction only, no distance, no chg: `(f c) 0`.
  Cmd(p0_, ChangeView(protocol::ViewWidth::kNormal, protocol::ViewQuality::kLow));
  const protocol::See see = w().See(p0_);
  EXPECT_EQ(LandmarkLabels(see).size(), 20u);
  EXPECT_EQ(Text(*Find(see, "f c")), "((f c) 0)");
  EXPECT_EQ(Text(*Find(see, "f r t")), "((f r t) -31)");
  for (const SeenObject& o : see.objects) EXPECT_FALSE(o.dist.has_value()) << Text(o);
}

// --- Distance quantization (facts §4.3) ----------------------------------------------------------

TEST_F(SensorTest, BallDistanceIsQuantizedWithStep0_1) {
  // Ball 12.3 m straight ahead of (-5, 0): ln(12.3) = 2.50960 -> / 0.1 = 25.096 -> 25 ->
  // exp(2.5) = 12.1825 -> 12.2. Within 20 m, at rest: chg 0 0.
  w().Trainer(MoveBall(7.3, 0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "b")), "((b) 12.2 0 0 0)");
  // 20 m: ln 20 = 2.99573 -> 29.957 -> 30 -> exp(3.0) = 20.0855 -> 20.1. At 20.1 > 20 the
  // chg values are kept with probability 1 - (20.1 - 20) / 20 only; check dist and dir.
  w().Trainer(MoveBall(15, 0));
  const SeenObject ball = *Find(w().See(p0_), "b");
  EXPECT_DOUBLE_EQ(*ball.dist, 20.1);
  EXPECT_EQ(ball.dir, 0);
  // 3.5 m: ln 3.5 = 1.25276 -> 12.53 -> 13 -> exp(1.3) = 3.6693 -> 3.7.
  w().Trainer(MoveBall(-1.5, 0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "b")), "((b) 3.7 0 0 0)");
}

TEST_F(SensorTest, LandmarkDistanceIsQuantizedWithStep0_01) {
  // (f r t) from (-5, 0): d = sqrt(57.5^2 + 34^2) = 66.800 -> ln 4.20170 -> / 0.01 = 420.17
  // -> 420 -> exp(4.20) = 66.686 -> 66.7 (facts §4.3: d = 66.81 -> 66.7). With step 0.1 it
  // would also be 66.7 (42.02 -> 42); the centre flag at 5 m shows the finer step:
  // ln 5 = 1.60944 -> 160.94 -> 161 -> exp(1.61) = 5.0028 -> 5, whereas a ball at 5 m gives
  // 16.09 -> 16 -> exp(1.6) = 4.953 -> 5.0 as well; at 5.3 m: landmark ln 5.3 = 1.66771 ->
  // 167 -> exp(1.67) = 5.312 -> 5.3, ball 16.68 -> 17 -> exp(1.7) = 5.474 -> 5.5.
  EXPECT_EQ(Text(*Find(w().See(p0_), "f r t")), "((f r t) 66.7 -31)");
  w().Trainer(MovePlayer("T", 1, -5.3, 0, 0));
  w().Trainer(MoveBall(0, 0));
  const protocol::See see = w().See(p0_);
  EXPECT_DOUBLE_EQ(*Find(see, "f c")->dist, 5.3);
  EXPECT_DOUBLE_EQ(*Find(see, "b")->dist, 5.5);
}

// --- Players: identification by distance (facts §4.2, v<18 ranges) ------------------------------

TEST_F(SensorTest, NearPlayerIsFullyIdentified) {
  // T 2 at (5, 0), 10 m ahead, body 90, neck 30: ln 10 = 2.302585 -> 23.03 -> 23 ->
  // exp(2.3) = 9.974 -> 10. Within unum_far 20: `(p "T" 2) 10 0 dist_chg dir_chg body head`,
  // both at rest -> 0 0; body_dir = 90 - 0 = 90, head_dir = 90 + 30 - 0 = 120.
  w().Trainer(MovePlayer("T", 2, 5, 0, 90));
  Cmd(p1_, TurnNeck(30));
  w().Step();  // sees show the committed neck: the turn after the step
  EXPECT_EQ(Text(FindAll(w().See(p0_), ObjectName::Kind::kPlayer).at(0)),
            "((p \"T\" 2) 10 0 0 0 90 120)");
}

TEST_F(SensorTest, GoalieIsNamedSo) {
  // U 1 connected as goalie at (5, 3): d = sqrt(100 + 9) = 10.440 -> ln 2.34565 -> 23 ->
  // 10; dir atan2(3, 10) = 16.70 -> 17; body 180 relative to gaze 0 -> 180.
  w().Trainer(MovePlayer("U", 1, 5, 3, 180));
  EXPECT_EQ(Text(FindAll(w().See(p0_), ObjectName::Kind::kPlayer).at(0)),
            "((p \"U\" 1 goalie) 10 17 0 0 180 180)");
}

TEST_F(SensorTest, PlayerAt70MetresIsAnonymous) {
  // Observer at (-35, 0), T 2 at (35, 0): 70 m -> ln 4.24850 -> 42.48 -> 42 -> exp(4.2) =
  // 66.686 -> 66.7 > team_too_far 60: `(p) 66.7 0`.
  w().Trainer(MovePlayer("T", 1, -35, 0, 0));
  w().Trainer(MovePlayer("T", 2, 35, 0, 0));
  EXPECT_EQ(Text(FindAll(w().See(p0_), ObjectName::Kind::kPlayer).at(0)), "((p) 66.7 0)");
}

TEST_F(SensorTest, TeamOnlyBetweenTheRanges) {
  // With v18-style ranges (team_far 100, team_too_far 125.096) a player at 66.7 keeps its
  // team (66.7 < 100) but not its number (66.7 > unum_too_far 40): `(p "T") 66.7 0`.
  ServerParams p = NoNoise();
  p.team_far_length = 100;
  p.team_too_far_length = 125.096;
  Make(p);
  w().Trainer(MovePlayer("T", 1, -35, 0, 0));
  w().Trainer(MovePlayer("T", 2, 35, 0, 0));
  EXPECT_EQ(Text(FindAll(w().See(p0_), ObjectName::Kind::kPlayer).at(0)), "((p \"T\") 66.7 0)");
}

// --- Close range (facts §4.2: outside the cone but within visible_distance 3) -------------------

TEST_F(SensorTest, CloseBallAndPlayerBehind) {
  // Observer at (10, 10) facing 0. Ball at (8, 10): 2 m behind, dir 180 -> (B);
  // ln 2 = 0.6931 -> 6.93 -> 7 -> exp(0.7) = 2.0138 -> 2. T 2 at (10, 12.5): 2.5 m at dir 90
  // (outside |dir| < 45) -> (P); ln 2.5 = 0.9163 -> 9 -> exp(0.9) = 2.4596 -> 2.5.
  // Close entries carry no chg and no name details.
  w().Trainer(MovePlayer("T", 1, 10, 10, 0));
  w().Trainer(MoveBall(8, 10));
  w().Trainer(MovePlayer("T", 2, 10, 12.5, 0));
  const protocol::See see = w().See(p0_);
  EXPECT_EQ(Text(*Find(see, "B")), "((B) 2 180)");
  EXPECT_EQ(Text(*Find(see, "P")), "((P) 2.5 90)");
  EXPECT_FALSE(Find(see, "b").has_value());
  EXPECT_FALSE(Find(see, "p").has_value());
}

TEST_F(SensorTest, ObjectsBehindBeyond3MetresAreNotSeen) {
  // Ball 3.5 m behind (> visible_distance 3): omitted.
  w().Trainer(MovePlayer("T", 1, 10, 10, 0));
  w().Trainer(MoveBall(6.5, 10));
  const protocol::See see = w().See(p0_);
  EXPECT_FALSE(Find(see, "B").has_value());
  EXPECT_FALSE(Find(see, "b").has_value());
}

TEST_F(SensorTest, CloseFlagAndGoal) {
  // At (1, 0) facing 0 the centre flag is 1 m behind: (F), ln 1 = 0 -> 1, dir 180.
  w().Trainer(MovePlayer("T", 1, 1, 0, 0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "F")), "((F) 1 180)");
  // At (-51, 0) facing 0 the left goal is 1.5 m behind: (G); ln 1.5 = 0.405465 -> 40.55 ->
  // 41 -> exp(0.41) = 1.5068 -> 1.5.
  w().Trainer(MovePlayer("T", 1, -51, 0, 0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "G")), "((G) 1.5 180)");
}

// --- dist_chg / dir_chg (facts §4.4) -------------------------------------------------------------

TEST_F(SensorTest, MovingTowardAFlagGivesNegativeDistChg) {
  // Observer at (-10, 0) moving (0.45, 0), (f c) 10 m straight ahead (reported 10:
  // ln 10 -> 230.26 -> 230 -> 9.974 -> 10). rel_v = 0 - 0.45 = (-0.45, 0), e = (1, 0):
  // dist_chg_raw = -0.45; / 10 = -0.045 -> / 0.02 = -2.25 -> -2 -> -0.04 -> * 10 = -0.4.
  // dir_chg_raw = (0 * 1 - (-0.45) * 0) / 10 = 0 -> 0.
  w().Trainer(MovePlayer("T", 1, -10, 0, 0, 0.45, 0.0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "f c")), "((f c) 10 0 -0.4 0)");
  // Moving away (-0.45, 0): +0.4.
  w().Trainer(MovePlayer("T", 1, -10, 0, 0, -0.45, 0.0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "f c")), "((f c) 10 0 0.4 0)");
}

TEST_F(SensorTest, BallCrossingLeftToRightGivesPositiveDirChg) {
  // Observer at (-10, 0) facing 0; ball 10 m ahead at (0, 0) moving (0, 1), i.e. toward +y,
  // which is the observer's right (directions grow clockwise). rel_v = (0, 1), e = (1, 0):
  // dir_chg_raw = (1 * 1 - 0 * 0) / 10 = 0.1 rad = 5.7296 deg -> 5.7; dist_chg_raw = 0 -> 0.
  // Ball distance 10 (step 0.1: 23.03 -> 23 -> 9.974 -> 10).
  w().Trainer(MovePlayer("T", 1, -10, 0, 0));
  w().Trainer(MoveBall(0, 0, 0.0, 1.0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "b")), "((b) 10 0 0 5.7)");
  // Right to left: -5.7.
  w().Trainer(MoveBall(0, 0, 0.0, -1.0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "b")), "((b) 10 0 0 -5.7)");
  // Straight toward the observer at 1 m/cycle: dist_chg_raw = -1; / 10 = -0.1 -> -5 steps
  // -> -0.1 * 10 = -1; dir_chg 0.
  w().Trainer(MoveBall(0, 0, -1.0, 0.0));
  EXPECT_EQ(Text(*Find(w().See(p0_), "b")), "((b) 10 0 -1 0)");
}

TEST_F(SensorTest, ObserverMotionEntersThePlayerChg) {
  // Observer at (-5, 0) moving (0, 0.3) (to its right); T 2 at rest 10 m ahead at (5, 0).
  // rel_v = (0, -0.3): dir_chg_raw = (-0.3 * 1 - 0) / 10 = -0.03 rad = -1.7189 deg -> -1.7;
  // dist_chg_raw = 0 -> 0 (prints "0").
  w().Trainer(MovePlayer("T", 1, -5, 0, 0, 0.0, 0.3));
  w().Trainer(MovePlayer("T", 2, 5, 0, 0));
  EXPECT_EQ(Text(FindAll(w().See(p0_), ObjectName::Kind::kPlayer).at(0)),
            "((p \"T\" 2) 10 0 0 -1.7 0 0)");
}

// --- When a see arrives (facts §4.1: send_step 150 ms, 37.5 ms ticks) ---------------------------

// Sees per Step for `cycles` steps, after `warmup` steps with the chosen view mode: those of
// the tick after the cycle's think (sent first, with the old time), then the new cycle's.
std::vector<int> SeesPerCycle(protocol::ViewWidth width, protocol::ViewQuality quality, int cycles,
                              int warmup = 6) {
  World world(NoNoise(), 1);
  const int me = *world.Connect("T", false, 15);
  // The sense_body of the cycle it connected in, and the referee's play_on: not a step's.
  world.Trainer(ChangeMode("play_on"));
  world.TakeMessages(me);
  world.Trainer(MovePlayer("T", 1, -5, 0, 0));
  world.Trainer(MoveBall(-40, 0));
  EXPECT_TRUE(world.Command(me, ChangeView(width, quality)).ok());
  std::vector<int> out;
  for (int c = 0; c < warmup + cycles; ++c) {
    world.Step();
    int sees = 0, sense_bodies = 0;
    for (const protocol::ServerMessage& m : world.TakeMessages(me)) {
      if (const auto* s = std::get_if<protocol::See>(&m)) {
        ++sees;
        // A see before the sense_body is the one of the tick after the last cycle's think.
        EXPECT_EQ(s->time, sense_bodies == 0 ? world.time() - 1 : world.time());
      }
      if (std::holds_alternative<protocol::SenseBody>(m)) ++sense_bodies;
    }
    EXPECT_EQ(sense_bodies, 1) << "one sense_body every cycle";
    if (c >= warmup) out.push_back(sees);
  }
  return out;
}

int Sum(const std::vector<int>& v, size_t from, size_t n) {
  int s = 0;
  for (size_t i = from; i < from + n; ++i) s += v[i];
  return s;
}

TEST(SensorTimingTest, NormalHighSeesTwoOfEveryThreeCycles) {
  // 150 ms period over 100 ms cycles: 4 ticks of 37.5 ms; cycles have 3, 3, 2 ticks (8 per
  // 300 ms), so any 3 consecutive cycles hold 2 periods: exactly 2 sees, never 2 in one
  // cycle. 30 cycles -> 20 sees.
  const std::vector<int> sees =
      SeesPerCycle(protocol::ViewWidth::kNormal, protocol::ViewQuality::kHigh, 30);
  for (size_t i = 0; i + 3 <= sees.size(); ++i) EXPECT_EQ(Sum(sees, i, 3), 2) << "cycles " << i;
  for (int n : sees) EXPECT_LE(n, 1);
  EXPECT_EQ(Sum(sees, 0, 30), 20);
}

TEST(SensorTimingTest, DefaultViewIsNormalHigh) {
  // Without change_view: the same 2-of-3 pattern from the first cycles on.
  World world(NoNoise(), 1);
  const int me = *world.Connect("T", false, 15);
  world.Trainer(ChangeMode("play_on"));
  int total = 0;
  for (int c = 0; c < 30; ++c) {
    world.Step();
    for (const protocol::ServerMessage& m : world.TakeMessages(me)) {
      total += std::holds_alternative<protocol::See>(m);
    }
  }
  EXPECT_EQ(total, 20);
}

TEST(SensorTimingTest, NarrowSeesAtLeastOncePerCycle) {
  // Narrow: 75 ms = 2 ticks; 3 or 2 ticks per cycle -> 1 or 2 sees each cycle; 8 ticks per
  // 3 cycles -> 4 sees; 30 cycles -> 40.
  const std::vector<int> sees =
      SeesPerCycle(protocol::ViewWidth::kNarrow, protocol::ViewQuality::kHigh, 30);
  for (int n : sees) EXPECT_GE(n, 1);
  for (size_t i = 0; i + 3 <= sees.size(); ++i) EXPECT_EQ(Sum(sees, i, 3), 4) << "cycles " << i;
  EXPECT_EQ(Sum(sees, 0, 30), 40);
}

TEST(SensorTimingTest, WideSeesOnceEveryThreeCycles) {
  // Wide: 300 ms = 8 ticks = exactly 3 cycles -> 1 see in every 3 consecutive cycles.
  const std::vector<int> sees =
      SeesPerCycle(protocol::ViewWidth::kWide, protocol::ViewQuality::kHigh, 30);
  for (size_t i = 0; i + 3 <= sees.size(); ++i) EXPECT_EQ(Sum(sees, i, 3), 1) << "cycles " << i;
  EXPECT_EQ(Sum(sees, 0, 30), 10);
}

TEST(SensorTimingTest, LowQualityHalvesThePeriod) {
  // normal low: 150 / 2 = 75 ms, as narrow high: 40 sees in 30 cycles; wide low: 150 ms,
  // as normal high: 20.
  EXPECT_EQ(Sum(SeesPerCycle(protocol::ViewWidth::kNormal, protocol::ViewQuality::kLow, 30), 0, 30),
            40);
  EXPECT_EQ(Sum(SeesPerCycle(protocol::ViewWidth::kWide, protocol::ViewQuality::kLow, 30), 0, 30),
            20);
}

// Real time on rcssserver's StandardTimer clock: a world driven tick by tick, 10 ms each,
// with the step and visual ticks where IsStepTick and IsVisualTick put them. Each see a
// player gets is noted with its offset from the start of its cycle (the last step).
class RealTimeClock {
 public:
  explicit RealTimeClock(World* world) : world_(world) {}
  struct Seen {
    int cycle;      // steps so far
    int offset_ms;  // since the last step
  };
  // `ticks` ticks; the player's messages taken after each, passed to `on` in order.
  void Run(int ticks, int me, const std::function<void(const protocol::ServerMessage&, Seen)>& on) {
    for (int i = 0; i < ticks; ++i) {
      tick_ = tick_ % 30 + 1;
      if (IsStepTick(tick_)) {
        world_->Advance();
        ++cycle_;
        offset_ms_ = 0;
      } else {
        offset_ms_ += 10;
      }
      if (IsVisualTick(tick_)) world_->VisualTick();
      if (me < 0) continue;
      for (const protocol::ServerMessage& m : world_->TakeMessages(me)) on(m, {cycle_, offset_ms_});
    }
  }

 private:
  World* world_;
  int tick_ = 0, cycle_ = 0, offset_ms_ = 0;
};

TEST(RealTimeSensorTest, TheVisualTicksAreStandardTimersOnItsTenMillisecondClock) {
  std::vector<int> visual, step;
  for (int t = 1; t <= 30; ++t) {
    if (IsVisualTick(t)) visual.push_back(t);
    if (IsStepTick(t)) step.push_back(t);
  }
  // ceil(37.5 c / 10) for c = 1..8; steps every 100 ms.
  EXPECT_THAT(visual, testing::ElementsAre(4, 8, 12, 15, 19, 23, 27, 30));
  EXPECT_THAT(step, testing::ElementsAre(10, 20, 30));
}

// The see offsets (ms into the cycle) of a player in normal and high view that connected
// `connect_ticks` ticks after the server started, over 30 cycles: each cycle's offsets.
std::vector<std::vector<int>> RealTimeSeeOffsets(int connect_ticks, bool synchronize) {
  World world(NoNoise(), 1);
  RealTimeClock clock(&world);
  clock.Run(connect_ticks, -1, nullptr);
  const int me = *world.Connect("T", false, 15);
  world.TakeMessages(me);
  // Appendix C: narrow and low until a cycle of 3 sees is followed by one of 2; at the next
  // see, normal and high again.
  int sees = -1, last = -1;
  bool armed = false, synchronized = !synchronize;
  if (synchronize) {
    EXPECT_TRUE(world.Command(me, ChangeView(ViewWidth::kNarrow, ViewQuality::kLow)).ok());
  }
  for (int i = 0; i < 300 && !synchronized; ++i) {
    clock.Run(1, me, [&](const protocol::ServerMessage& m, RealTimeClock::Seen) {
      if (synchronized) return;
      if (std::holds_alternative<protocol::SenseBody>(m)) {
        armed = last == 3 && sees == 2;
        last = sees;
        sees = 0;
      } else if (std::holds_alternative<protocol::See>(m) && sees >= 0) {
        if (armed) {
          EXPECT_TRUE(world.Command(me, ChangeView(ViewWidth::kNormal, ViewQuality::kHigh)).ok());
          synchronized = true;
        }
        ++sees;
      }
    });
  }
  EXPECT_TRUE(synchronized);
  std::map<int, std::vector<int>> by_cycle;
  int first = -1;
  clock.Run(300, me, [&](const protocol::ServerMessage& m, RealTimeClock::Seen at) {
    if (first < 0) first = at.cycle;
    by_cycle[at.cycle];
    if (std::holds_alternative<protocol::See>(m)) by_cycle[at.cycle].push_back(at.offset_ms);
  });
  std::vector<std::vector<int>> out;
  for (int c = first + 1; c < first + 28; ++c) out.push_back(by_cycle[c]);
  return out;
}

TEST(RealTimeSensorTest, SeesComeAtTheOffsetsOfTableC3AsThePlayerHappenedToConnect) {
  // Table C.3 of the dissertation: by when a client connects, its sees in normal view come
  // at 0 and 50 ms, 20 and 70, 30 and 80, or 40 and 90 ms into consecutive cycles (37.5 ms
  // ticks rounded to the server's 10 ms clock), and none in the third cycle.
  std::set<std::pair<int, int>> pairs;
  for (int connect = 0; connect < 30; ++connect) {
    const std::vector<std::vector<int>> offsets = RealTimeSeeOffsets(connect, false);
    for (size_t c = 1; c + 1 < offsets.size(); ++c) {
      ASSERT_LE(offsets[c].size(), 1u) << "connect tick " << connect;
      if (offsets[c].empty() || !offsets[c - 1].empty()) continue;
      // The first see of a pair: the next cycle has the second, the one after none.
      ASSERT_EQ(offsets[c + 1].size(), 1u) << "connect tick " << connect << ", cycle " << c;
      if (c + 2 < offsets.size()) {
        EXPECT_TRUE(offsets[c + 2].empty());
      }
      pairs.insert({offsets[c][0], offsets[c + 1][0]});
    }
  }
  EXPECT_THAT(pairs, testing::ElementsAre(std::pair(0, 50), std::pair(20, 70), std::pair(30, 80),
                                          std::pair(40, 90)));
}

TEST(RealTimeSensorTest, AppendixCSynchronizationPutsEverySeeAtZeroAndFiftyMilliseconds) {
  // Whenever the player connected, the view-mode switch of Appendix C (Figure C.2) leaves
  // its sees at 0 ms of one cycle and 50 ms of the next: the earliest pair of Table C.3.
  for (int connect = 0; connect < 30; ++connect) {
    const std::vector<std::vector<int>> offsets = RealTimeSeeOffsets(connect, true);
    int sees = 0;
    for (size_t c = 0; c < offsets.size(); ++c) {
      for (int ms : offsets[c]) {
        EXPECT_TRUE(ms == 0 || ms == 50) << "connect tick " << connect << ": " << ms << " ms";
        if (ms == 50 && c > 0) {
          EXPECT_THAT(offsets[c - 1], testing::ElementsAre(0)) << "connect tick " << connect;
        }
        ++sees;
      }
    }
    EXPECT_EQ(sees, 18) << "2 in every 3 of 27 cycles, connect tick " << connect;
  }
}

// What an in-process player reads is what a player over UDP reads: every number of every
// see and sense_body is the very double its text (the server's %g, 6 significant digits)
// parses back to. Before, a distance of 12.300000000000001 read as 12.3 over UDP, and
// trials over UDP took other branches (issue 17 item 5: 3 of 20 Givengo trainings identical).
TEST(SensorTextTest, EverySensedNumberIsTheDoubleItsTextReadsBackAs) {
  World world(ServerParams(), 7);  // noise on
  std::vector<int> ids;
  for (const char* team : {"A", "A", "B"}) ids.push_back(*world.Connect(team, false, 15));
  world.Trainer(MovePlayer("A", 1, -10, 0, 0));
  world.Trainer(MovePlayer("A", 2, 5, 8, 90));
  world.Trainer(MovePlayer("B", 1, 12, -6, 180));
  world.Trainer(MoveBall(-9, 0.5, 1.2, 0.3));
  world.Trainer(ChangeMode("play_on"));
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  auto same_opt = [&](const std::optional<double>& a, const std::optional<double>& b) {
    return a.has_value() == b.has_value() && (!a || same(*a, *b));
  };
  int numbers = 0;
  for (int c = 0; c < 60; ++c) {
    for (size_t i = 0; i < ids.size(); ++i) {
      (void)world.Command(ids[i], c % 3 == 0 ? Turn(40.0 + 7 * static_cast<double>(i)) : Dash(70));
    }
    world.Step();
    for (int id : ids) {
      for (const protocol::ServerMessage& m : world.TakeMessages(id)) {
        absl::StatusOr<protocol::ServerMessage> read =
            protocol::ParseServerMessage(protocol::FormatServerMessage(m, 15));
        ASSERT_TRUE(read.ok()) << read.status();
        if (const auto* see = std::get_if<protocol::See>(&m)) {
          const auto& back = std::get<protocol::See>(*read);
          ASSERT_EQ(back.objects.size(), see->objects.size());
          for (size_t k = 0; k < see->objects.size(); ++k) {
            const protocol::SeenObject& a = see->objects[k];
            const protocol::SeenObject& b = back.objects[k];
            SCOPED_TRACE(protocol::FormatServerMessage(m, 15));
            EXPECT_TRUE(same_opt(a.dist, b.dist));
            EXPECT_TRUE(same(a.dir, b.dir));
            EXPECT_TRUE(same_opt(a.dist_chg, b.dist_chg));
            EXPECT_TRUE(same_opt(a.dir_chg, b.dir_chg));
            EXPECT_TRUE(same_opt(a.body_dir, b.body_dir));
            EXPECT_TRUE(same_opt(a.head_dir, b.head_dir));
            numbers += 6;
          }
        } else if (const auto* sb = std::get_if<protocol::SenseBody>(&m)) {
          const auto& back = std::get<protocol::SenseBody>(*read);
          EXPECT_TRUE(same(sb->speed, back.speed)) << sb->speed;
          EXPECT_TRUE(same(sb->speed_dir, back.speed_dir));
          EXPECT_TRUE(same(sb->head_angle, back.head_angle));
          numbers += 3;
        }
      }
    }
  }
  EXPECT_GT(numbers, 3000);
}

}  // namespace
}  // namespace mural::sim
