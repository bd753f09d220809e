// Best-first search for a role's action sequence in a frozen, discretized snapshot of the
// world (§3.3.2, §3.3.9), and the summarization of its solution into MuRAL-PL actions the
// way Appendix B stores them.
//
// The snapshot is in the role's rotated relative frame, in grid cells of `gridunit` metres
// (cell (i, j) covers [i u, (i+1) u) x [j u, (j+1) u)). Operators: move one cell north,
// south, east or west (GotoPosition without the ball, DribbleBall with it; branching 4),
// GotoArea (straight to the goal area), PassBall (to the receiver, when no opponent can cut
// the lane) and InterceptBall. f = g + h' with g the depth and, for the moving operators,
// h' = h1 + h2 + undoCost: h1 the proximity heuristic (player_cost 2 / (Manhattan distance
// + 0.1)^2, times 5 for opponents, summed), h2 = d^2 to the target, undoCost 1000 for
// reversing the previous move; h' = 0 for PassBall and InterceptBall.
// A cell is expanded at most once (graph search) and at most max_expansions cells are.
//
//   SearchProblem p{.me = {0, 0}, .has_ball = true, .goal = Goal::kPass, .receiver = {{6, 0}}};
//   p.opponents = {{3, 0}};
//   std::optional<Solution> s = Search(p);   // dribble around, then pass
//   std::vector<plans::Action> actions = Summarize(*s, p, "A", "B");
#ifndef MURAL_AGENT_LEARNING_SEARCH_H_
#define MURAL_AGENT_LEARNING_SEARCH_H_

#include <optional>
#include <string>
#include <vector>

#include "agent/learning/geometry.h"
#include "plans/model.h"

namespace mural::agent {

struct Cell {
  int x = 0, y = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

// The centre of a grid cell in relative coordinates (cell (4, 0) at u = 1.5: (6.75, 0.75)).
Vec2 CellCentre(const Cell& c, double gridunit);
Cell CellOf(const Vec2& rel, double gridunit);

enum class Goal {
  kReachArea,  // the step's postcondition puts this role in a region (e.g. Givengo step 20)
  kPass,       // the role has the ball and the postcondition gives it to `receiver`
  kReceive,    // ready-to-receive-pass and has-ball: intercept
};

struct SearchProblem {
  Cell me;
  bool has_ball = false;
  Goal goal = Goal::kReachArea;
  std::optional<Quad> area;      // kReachArea: the region, in relative metres
  std::optional<Cell> receiver;  // kPass
  std::vector<Cell> teammates;   // other team members (cost, and they block cells)
  std::vector<Cell> opponents;
  double gridunit = 1.5;
  int max_depth = 8;
  int max_expansions = 20000;  // cells; beyond it the search gives up
  // Passing model: a pass reaches its receiver unless an opponent stands within
  // `lane_radius` metres of the segment between passer and receiver, strictly between them.
  double lane_radius = 2.0;
  // kReachArea ends in a cell whose centre is `reach_margin` metres inside the region along
  // both grid axes: the skills stop within 1.5 m of a waypoint (DribbleBall's tolerance), so
  // a waypoint on the region's edge would leave the player outside it.
  double reach_margin = 1.5;
};

struct Operator {
  enum class Kind { kNorth, kSouth, kEast, kWest, kGotoArea, kPass, kIntercept };
  Kind kind;
};

struct Solution {
  std::vector<Operator> operators;
  std::vector<Cell> path;  // my cell after each operator
  int expanded = 0;        // nodes taken from the open list
};

// The proximity heuristic h1 at `at`, over every player of the snapshot.
double ProximityHeuristic(const SearchProblem& p, const Cell& at);
// Whether a pass from `from` to the receiver can be cut in the frozen world.
bool LaneClear(const SearchProblem& p, const Cell& from);

// nullopt when no sequence within max_depth reaches the goal.
std::optional<Solution> Search(const SearchProblem& p);

// The solution as MuRAL-PL actions for `role` (Appendix B): a run of dribble moves becomes
// one dribble-ball-rel through the cell centres where it turns and where it ends; a run of
// goto moves one goto-position-rel to its last cell; GotoArea goto-area-rel with the area's
// corners; PassBall pass-ball ROLE RECEIVER; InterceptBall intercept-ball ROLE.
std::vector<plans::Action> Summarize(const Solution& s, const SearchProblem& p,
                                     const std::string& role, const std::string& receiver_role);

}  // namespace mural::agent

#endif  // MURAL_AGENT_LEARNING_SEARCH_H_
