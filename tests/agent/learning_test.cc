// The pure parts of MuRAL learning, against numbers worked by hand: rotations (Fig. 4.5),
// the plans' frames (DESIGN §3's worked checks on Appendix A), influence and similarity
// (Eq. 3.1-3.2, Fig. 3.11), and case selection (§3.4.3).
#include <cmath>

#include "agent/learning/geometry.h"
#include "agent/learning/matching.h"
#include "agent/learning/search.h"
#include "agent/learning/selection.h"
#include "agent/learning/similarity.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "plans/parser.h"

namespace mural::agent {
namespace {

using ::testing::ElementsAre;
constexpr double kPi = 3.14159265358979323846;
double Rad(double d) { return d * kPi / 180; }

TEST(RotationTest, Figure45AndThePlansLimits) {
  EXPECT_THAT(RotationCandidates(80, 15), ElementsAre(0, 15, 30, -15, -30));
  EXPECT_THAT(RotationCandidates(120, 15), ElementsAre(0, 15, 30, 45, 60, -15, -30, -45, -60));
  EXPECT_THAT(RotationCandidates(120, 30), ElementsAre(0, 30, 60, -30, -60));
  EXPECT_THAT(RotationCandidates(0, 0), ElementsAre(0));  // Interceptball: no limit given
}

// The centre of the region of condition `cond` of role `role` in a step's precondition
// (or postcondition), in the role's frame.
Vec2 RegionCentre(const plans::Plan& p, int step, bool pre, int role, int cond) {
  const plans::Step& s = *p.FindStep(step);
  const plans::Condition& c = (pre ? s.precondition : s.postcondition).roles[role].conditions[cond];
  absl::StatusOr<Quad> q = RegionFromArgs(c.args, 1);
  EXPECT_TRUE(q.ok());
  return q.ok() ? Centre(*q) : Vec2::Zero();
}

void ExpectNear(const Vec2& a, const Vec2& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
}

TEST(FramesTest, GivengoRolesAgree) {
  absl::StatusOr<plans::Plan> p = plans::ParsePlanFile("plans/library/givengo.mpl");
  ASSERT_TRUE(p.ok()) << p.status();
  const Vec2 a(0, 0), b(8, 6);
  const double view_a = Rad(56.3099), view_b = Rad(225);
  // A sees B's region centred at (9.43, -3.33): 10 m at -19.4 degrees, global 36.9: (8, 6).
  const Vec2 b_from_a = RegionCentre(*p, 10, true, 0, 1);
  ExpectNear(b_from_a, Vec2(9.43, -3.3275), 1e-9);
  ExpectNear(RelToGlobal(b_from_a, a, view_a), b, 0.01);
  // B sees A at (9.90, -1.41): back at (0, 0).
  ExpectNear(RelToGlobal(RegionCentre(*p, 10, true, 1, 1), b, view_b), a, 0.01);
  // Step 20: A's target region centred at (-2, 10), and B's view of it agrees to 0.01 m.
  const Vec2 target_a = RelToGlobal(RegionCentre(*p, 20, false, 0, 0), a, view_a);
  const Vec2 target_b = RelToGlobal(RegionCentre(*p, 20, false, 1, 0), b, view_b);
  ExpectNear(target_a, Vec2(-2, 10), 0.01);
  ExpectNear(target_b, target_a, 0.01);
  // And back: the global point in A's frame is the region centre again.
  ExpectNear(GlobalToRel(target_a, a, view_a), RegionCentre(*p, 20, false, 0, 0), 1e-9);
}

TEST(FramesTest, SinglepassAndUefaFourwaypass) {
  absl::StatusOr<plans::Plan> single = plans::ParsePlanFile("plans/library/singlepass.mpl");
  ASSERT_TRUE(single.ok());
  // A (view 90) sees B 15 m straight ahead; B (view 270) sees A 15 m ahead.
  const Vec2 b = RelToGlobal(RegionCentre(*single, 10, true, 0, 1), {0, 0}, Rad(90));
  ExpectNear(b, Vec2(0, 15), 1e-9);
  ExpectNear(RelToGlobal(RegionCentre(*single, 10, true, 1, 1), b, Rad(270)), Vec2(0, 0), 1e-9);

  absl::StatusOr<plans::Plan> uefa = plans::ParsePlanFile("plans/library/uefa_fourwaypass.mpl");
  ASSERT_TRUE(uefa.ok());
  // With A at (0, 0), view 45: B at (15, 0), C at (15, 15), A's step-3 target at (0, 15).
  ExpectNear(RelToGlobal(RegionCentre(*uefa, 1, true, 0, 1), {0, 0}, Rad(45)), Vec2(15, 0), 0.01);
  ExpectNear(RelToGlobal(RegionCentre(*uefa, 1, true, 0, 2), {0, 0}, Rad(45)), Vec2(15, 15), 0.01);
  ExpectNear(RelToGlobal(RegionCentre(*uefa, 3, false, 0, 1), {0, 0}, Rad(45)), Vec2(0, 15), 0.01);
}

TEST(FramesTest, AbsoluteRegionsAndInsideTest) {
  absl::StatusOr<plans::Plan> p = plans::ParsePlanFile("plans/library/centerpass.mpl");
  ASSERT_TRUE(p.ok());
  // Centerpass R2 = (95 0 10 20): abs centre (100, 10), server (47.5, -24).
  const Vec2 r2 = RegionCentre(*p, 1, false, 0, 0);
  ExpectNear(r2, Vec2(100, 10), 1e-9);
  ExpectNear(AbsToGlobal(r2), Vec2(47.5, -24), 1e-9);
  absl::StatusOr<Quad> q =
      RegionFromArgs(p->FindStep(1)->postcondition.roles[0].conditions[0].args, 1);
  ASSERT_TRUE(q.ok());
  EXPECT_TRUE(Inside(*q, Vec2(96, 19)));
  EXPECT_FALSE(Inside(*q, Vec2(94, 5)));
}

TEST(SimilarityTest, Figure311Weights) {
  EXPECT_EQ(InfluenceWeight(0), 2.0);    // 1 / 0.5
  EXPECT_EQ(InfluenceWeight(1), 0.5);    // 1 / (0.5 - 0.75 + 2.25)
  EXPECT_EQ(InfluenceWeight(2), 0.125);  // 1 / (0.5 - 1.5 + 9)
  EXPECT_EQ(InfluenceWeight(3), 0.0);
  // One player's region: 2 + 8 * 0.5 + 16 * 0.125 = 8, the count penalty.
  EXPECT_EQ(2 + 8 * InfluenceWeight(1) + 16 * InfluenceWeight(2), kPlayerPenalty);
}

TEST(SimilarityTest, AConstellationWorkedByHand) {
  using plans::GridCell;
  EXPECT_EQ(ConstellationDifference({{3, 1}}, {{3, 1}}), 0);
  // One opponent one cell apart: row y=0 differs by .125+.375+1.5+1.5+.375+.125 = 4, rows
  // y=+-1 by 1 each, rows y=+-2 by .25 each: 6.5 over 1 opponent, below the threshold 8.
  EXPECT_DOUBLE_EQ(ConstellationDifference({{0, 0}}, {{1, 0}}), 6.5);
  EXPECT_TRUE(Similar({{0, 0}}, {{1, 0}}));
  // Three cells apart the regions do not overlap: 8 + 8 = 16 > 8.
  EXPECT_DOUBLE_EQ(ConstellationDifference({{0, 0}}, {{5, 0}}), 16);
  EXPECT_FALSE(Similar({{0, 0}}, {{5, 0}}));
  // A case with two opponents against a situation with one of them: the other's 8 over one
  // opponent, plus the penalty 8 for the missing one: 16, exactly the threshold 2 * 8.
  EXPECT_DOUBLE_EQ(ConstellationDifference({{0, 0}, {9, 9}}, {{0, 0}}), 16);
  EXPECT_TRUE(Similar({{0, 0}, {9, 9}}, {{0, 0}}));
  // Overlapping influences add: two players in one cell weigh 4 there.
  EXPECT_DOUBLE_EQ(ConstellationDifference({{0, 0}, {0, 0}}, {{0, 0}}), 8.0 / 1 + 8);
  // A case without a constellation does not depend on opponents.
  EXPECT_TRUE(Similar({}, {{1, 2}, {3, 4}}));
}

TEST(SelectionTest, UntriedCasesAreUniform) {
  EXPECT_THAT(SelectionProbabilities({{0, 0}, {0, 0}, {0, 0}, {0, 0}}),
              ElementsAre(0.25, 0.25, 0.25, 0.25));
}

// §3.4.3's two worked examples, to the digits printed. Their pairs read (S, S + F): the
// first's (1,2) is "raw success rate=0.5 (1/2)", so S = 1, F = 1.
TEST(SelectionTest, TheTextsFirstExample) {
  const std::vector<double> p = SelectionProbabilities({{0, 0}, {0, 0}, {1, 1}, {2, 1}, {0, 0}});
  const std::vector<double> printed = {0.145631, 0.145631, 0.262136, 0.300971, 0.145631};
  ASSERT_EQ(p.size(), printed.size());
  for (size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], printed[i], 5e-7) << "c_" << i + 1;
  // By hand: rates 0, 0, 1/2, 2/3, 0; totalTrials 1+2+2+3 = 8, contribution 5/8; total
  // 7/6 + 25/8 = 4.291667; P(c_1) = 0.625 / 4.291667 = 0.145631.
  EXPECT_NEAR(p[0], 0.625 / (7.0 / 6 + 25.0 / 8), 1e-12);
}

// The second: with more trials the untried cases fade (0.042 against 0.146).
TEST(SelectionTest, TheTextsSecondExample) {
  const std::vector<double> p =
      SelectionProbabilities({{1, 4}, {12, 22}, {0, 0}, {1, 1}, {1, 0}, {0, 0}, {0, 0}});
  const std::vector<double> printed = {0.110832, 0.163342,  0.0421642, 0.213833,
                                       0.385501, 0.0421642, 0.0421642};
  ASSERT_EQ(p.size(), printed.size());
  for (size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], printed[i], 5e-7) << "c_" << i + 1;
  // In the limit of many trials the untried cases' share goes to zero.
  const std::vector<double> huge = SelectionProbabilities({{500, 500}, {0, 0}});
  EXPECT_LT(huge[1], 0.01);
  double sum = 0;
  for (double x : p) sum += x;
  EXPECT_NEAR(sum, 1, 1e-12);
}

TEST(SelectionTest, SelectIndexWalksTheCumulativeDistribution) {
  const std::vector<double> p = {0.2, 0.5, 0.3};
  EXPECT_EQ(SelectIndex(p, 0.0), 0u);
  EXPECT_EQ(SelectIndex(p, 0.19), 0u);
  EXPECT_EQ(SelectIndex(p, 0.2), 1u);
  EXPECT_EQ(SelectIndex(p, 0.69), 1u);
  EXPECT_EQ(SelectIndex(p, 0.99), 2u);
}

}  // namespace
}  // namespace mural::agent

namespace mural::agent {
namespace {

TEST(SearchTest, CellCentresAsAppendixB) {
  // `dribble-ball-rel A 6.75 0.75` is cell (4, 0) at u = 1.5.
  const Vec2 c = CellCentre({4, 0}, 1.5);
  EXPECT_DOUBLE_EQ(c.x(), 6.75);
  EXPECT_DOUBLE_EQ(c.y(), 0.75);
  EXPECT_TRUE((CellOf({6.75, 0.75}, 1.5) == Cell{4, 0}));
  EXPECT_TRUE((CellOf({-0.1, 2.9}, 1.5) == Cell{-1, 1}));
}

TEST(SearchTest, ProximityHeuristicByHand) {
  SearchProblem p;
  p.teammates = {{3, 0}};  // Manhattan 3: 2 / 3.1^2 = 0.20812
  p.opponents = {{1, 1}};  // Manhattan 2: 2 / 2.1^2 * 5 = 2.26757
  EXPECT_NEAR(ProximityHeuristic(p, {0, 0}), 2 / (3.1 * 3.1) + 10 / (2.1 * 2.1), 1e-12);
}

TEST(SearchTest, AClearLaneIsASinglePass) {
  SearchProblem p;
  p.me = {0, 0};
  p.has_ball = true;
  p.goal = Goal::kPass;
  p.receiver = Cell{6, 0};
  std::optional<Solution> s = Search(p);
  ASSERT_TRUE(s.has_value());
  ASSERT_EQ(s->operators.size(), 1u);
  EXPECT_EQ(s->operators[0].kind, Operator::Kind::kPass);
  const std::vector<plans::Action> a = Summarize(*s, p, "A", "B");
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].name, "pass-ball");
  EXPECT_EQ(a[0].args[1].symbol, "B");
}

TEST(SearchTest, ABlockedLaneIsDribbledAround) {
  // Passer in cell (0, 0) (centre (0.75, 0.75)), receiver in (6, 0) (9.75, 0.75), an
  // opponent on the lane in (3, 0) (5.25, 0.75). Sideways from the start the lane stays
  // cut for two cells (from (0, 2) the opponent is |9 * -3 - (-3) * 4.5| / |(9, -3)| =
  // 1.42 m from it, under the 2 m lane radius). Best-first is not shortest-first: h2 = d^2
  // toward the receiver pulls it east, the opponent's cost (5 * 2 / (m + 0.1)^2) pushes it
  // off the line, and it passes from beyond the opponent, who is then behind the lane:
  // east, east, north, east, east, pass. Appendix B keeps cases of this shape
  // ("dribble-ball-rel A 6.75 0.75 6.75 -2.25" then "pass-ball A B").
  SearchProblem p;
  p.me = {0, 0};
  p.has_ball = true;
  p.goal = Goal::kPass;
  p.receiver = Cell{6, 0};
  p.opponents = {{3, 0}};
  EXPECT_FALSE(LaneClear(p, {0, 0}));
  EXPECT_FALSE(LaneClear(p, {0, 2}));
  EXPECT_TRUE(LaneClear(p, {0, 3}));
  std::optional<Solution> s = Search(p);
  ASSERT_TRUE(s.has_value());
  using K = Operator::Kind;
  ASSERT_EQ(s->operators.size(), 6u);
  const K expected[] = {K::kEast, K::kEast, K::kNorth, K::kEast, K::kEast, K::kPass};
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(s->operators[i].kind, expected[i]) << i;
  EXPECT_TRUE(LaneClear(p, s->path.back()));
  // Summarized: one dribble through the cell centres where it turns and where it ends
  // ((2, 0), (2, -1), (4, -1) at u = 1.5), then the pass.
  const std::vector<plans::Action> a = Summarize(*s, p, "A", "B");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].name, "dribble-ball-rel");
  const double want[] = {3.75, 0.75, 3.75, -0.75, 6.75, -0.75};
  ASSERT_EQ(a[0].args.size(), 7u);
  for (size_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(a[0].args[i + 1].number, want[i]) << i;
  EXPECT_EQ(a[1].name, "pass-ball");
}

TEST(SearchTest, ReachAreaWithoutTheBallIsGotoArea) {
  SearchProblem p;
  p.me = {0, 0};
  p.goal = Goal::kReachArea;
  p.area = Quad{Vec2(3.74, 7.9), Vec2(6.52, 3.74), Vec2(10.68, 6.52), Vec2(7.9, 10.68)};
  std::optional<Solution> s = Search(p);
  ASSERT_TRUE(s.has_value());
  ASSERT_EQ(s->operators.size(), 1u);
  const std::vector<plans::Action> a = Summarize(*s, p, "A", "");
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].name, "goto-area-rel");
  EXPECT_EQ(a[0].args.size(), 9u);  // the role and four corners
  EXPECT_EQ(a[0].args[1].number, 3.74);
}

TEST(SearchTest, ReceivingIsIntercepting) {
  SearchProblem p;
  p.goal = Goal::kReceive;
  std::optional<Solution> s = Search(p);
  ASSERT_TRUE(s.has_value());
  const std::vector<plans::Action> a = Summarize(*s, p, "B", "");
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].name, "intercept-ball");
}

TEST(SearchTest, DepthLimitAndUndoPenalty) {
  SearchProblem p;
  p.me = {0, 0};
  p.has_ball = true;
  p.goal = Goal::kPass;
  p.receiver = Cell{6, 0};
  // A wall of opponents across the lane and beside it: no pass within 2 moves.
  p.opponents = {{3, -3}, {3, -2}, {3, -1}, {3, 0}, {3, 1}, {3, 2}, {3, 3}};
  p.max_depth = 2;
  EXPECT_FALSE(Search(p).has_value());
}

}  // namespace
}  // namespace mural::agent

namespace mural::agent {
namespace {

class GivengoMatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<plans::Plan> p = plans::ParsePlanFile("plans/library/givengo.mpl");
    ASSERT_TRUE(p.ok()) << p.status();
    plan_ = *p;
  }
  // A at (0, 0) with the ball, B (number 2) at (8, 6): DESIGN §3's worked constellation.
  Situation AsA(double gaze_deg) const {
    Situation s;
    s.pos = {0, 0};
    s.gaze = Rad(gaze_deg);
    s.unum = 1;
    s.has_ball = true;
    s.teammates = {{2, {8, 6}, false}};
    return s;
  }
  const plans::ConditionSet& Pre() const { return plan_.FindStep(10)->precondition; }
  plans::Plan plan_;
};

TEST_F(GivengoMatchTest, ThePasserTakesRoleAAndAssignsB) {
  std::optional<Match> m = MatchStep(plan_, Pre(), AsA(56.3099));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->role, "A");
  EXPECT_EQ(m->rotation, 0);
  EXPECT_EQ(m->assignment.at("A"), 1);
  EXPECT_EQ(m->assignment.at("B"), 2);
}

TEST_F(GivengoMatchTest, TheReceiverTakesRoleB) {
  Situation s;
  s.pos = {8, 6};
  s.gaze = Rad(225);
  s.unum = 2;
  s.teammates = {{1, {0, 0}, true}};
  std::optional<Match> m = MatchStep(plan_, Pre(), s);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->role, "B");
  EXPECT_EQ(m->assignment.at("A"), 1);
}

TEST_F(GivengoMatchTest, RotationsMakeUpForTheViewDirection) {
  // Looking 60 degrees clockwise of the plan's view direction: no positive rotation and
  // no rotation of 0 fits; a negative one does, and -60 fits exactly.
  std::optional<Match> m = MatchStep(plan_, Pre(), AsA(116.3099));
  ASSERT_TRUE(m.has_value());
  EXPECT_LT(m->rotation, 0);
  EXPECT_EQ(MatchRole(plan_, Pre(), AsA(116.3099), *m).value(), m->rotation);
  Match roles{"A", 0, {{"A", 1}, {"B", 2}}};
  EXPECT_TRUE(MatchRole(plan_, Pre(), AsA(56.3099), roles).has_value());
  // Beyond the limit (120: +-60) nothing fits.
  EXPECT_FALSE(MatchStep(plan_, Pre(), AsA(56.3099 + 150)).has_value());
}

TEST_F(GivengoMatchTest, NoTeammateInTheRegionNoMatch) {
  Situation s = AsA(56.3099);
  s.teammates = {{2, {-8, -6}, false}};
  EXPECT_FALSE(MatchStep(plan_, Pre(), s).has_value());
}

TEST_F(GivengoMatchTest, ExternalStateHoldsTheOpponentsNearTheRegions) {
  Situation s = AsA(56.3099);
  s.opponents = {{4, 3}, {40, 30}};
  const ExternalState e = ExternalStateOf(Pre(), "A", s, 0, 1.5);
  // (4, 3) in A's frame: (0.5547 * 4 + 0.8321 * 3, -0.8321 * 4 + 0.5547 * 3) = (4.72, -1.66),
  // cell (3, -2) at u = 1.5; (40, 30) is far outside the influence area.
  ASSERT_EQ(e.opponents.size(), 1u);
  EXPECT_EQ(e.opponents[0].x, 3);
  EXPECT_EQ(e.opponents[0].y, -2);
  // The area: the agent and B's region (x 5.96..12.9, y -6.8..0.14), 3 m around.
  EXPECT_NEAR(e.min.x(), -3, 1e-9);
  EXPECT_NEAR(e.max.x(), 15.9, 1e-9);
  EXPECT_NEAR(e.min.y(), -9.8, 1e-9);
  EXPECT_NEAR(e.max.y(), 3.14, 1e-9);
}

}  // namespace
}  // namespace mural::agent
