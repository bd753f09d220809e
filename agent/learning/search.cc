#include "agent/learning/search.h"

#include <cmath>
#include <cstdlib>
#include <queue>
#include <set>
#include <utility>

namespace mural::agent {
namespace {

constexpr double kAdjacencyOffset = 0.1, kPlayerCost = 2.0, kCostPenalty = 5.0;
constexpr double kUndoCost = 1000;

Cell Step(const Cell& c, Operator::Kind k) {
  switch (k) {
    case Operator::Kind::kNorth:
      return {c.x, c.y - 1};
    case Operator::Kind::kSouth:
      return {c.x, c.y + 1};
    case Operator::Kind::kEast:
      return {c.x + 1, c.y};
    case Operator::Kind::kWest:
      return {c.x - 1, c.y};
    default:
      return c;
  }
}

bool Opposite(Operator::Kind a, Operator::Kind b) {
  using K = Operator::Kind;
  return (a == K::kNorth && b == K::kSouth) || (a == K::kSouth && b == K::kNorth) ||
         (a == K::kEast && b == K::kWest) || (a == K::kWest && b == K::kEast);
}

bool Occupied(const SearchProblem& p, const Cell& c) {
  for (const Cell& t : p.teammates) {
    if (t == c) return true;
  }
  for (const Cell& o : p.opponents) {
    if (o == c) return true;
  }
  return false;
}

// The point the moving operators head for.
Vec2 Target(const SearchProblem& p) {
  if (p.goal == Goal::kReachArea && p.area) return Centre(*p.area);
  if (p.goal == Goal::kPass && p.receiver) return CellCentre(*p.receiver, p.gridunit);
  return CellCentre(p.me, p.gridunit);
}

// The cell's centre and the points `margin` from it along the grid axes are in the area.
bool WellInside(const Quad& area, const Vec2& c, double margin) {
  for (const Vec2& d :
       {Vec2(0, 0), Vec2(margin, 0), Vec2(-margin, 0), Vec2(0, margin), Vec2(0, -margin)}) {
    if (!Inside(area, c + d)) return false;
  }
  return true;
}

struct Node {
  Cell at;
  int depth = 0;
  int parent = -1;
  Operator op{Operator::Kind::kNorth};
  bool done = false;
};

}  // namespace

Vec2 CellCentre(const Cell& c, double u) { return Vec2((c.x + 0.5) * u, (c.y + 0.5) * u); }

Cell CellOf(const Vec2& rel, double u) {
  return {static_cast<int>(std::floor(rel.x() / u)), static_cast<int>(std::floor(rel.y() / u))};
}

double ProximityHeuristic(const SearchProblem& p, const Cell& at) {
  double h1 = 0;
  auto add = [&](const Cell& c, double factor) {
    const double m = std::abs(c.x - at.x) + std::abs(c.y - at.y);
    const double adjacency = m + kAdjacencyOffset;
    h1 += kPlayerCost / (adjacency * adjacency) * factor;
  };
  for (const Cell& t : p.teammates) add(t, 1.0);
  for (const Cell& o : p.opponents) add(o, kCostPenalty);
  return h1;
}

bool LaneClear(const SearchProblem& p, const Cell& from) {
  if (!p.receiver) return false;
  const Vec2 a = CellCentre(from, p.gridunit), b = CellCentre(*p.receiver, p.gridunit);
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 == 0) return true;
  for (const Cell& o : p.opponents) {
    const Vec2 q = CellCentre(o, p.gridunit);
    const double t = (q - a).dot(ab) / len2;
    if (t <= 0 || t >= 1) continue;
    if ((a + t * ab - q).norm() < p.lane_radius) return false;
  }
  return true;
}

std::optional<Solution> Search(const SearchProblem& p) {
  std::vector<Node> nodes = {Node{p.me, 0, -1, {Operator::Kind::kNorth}, false}};
  // Best first: lowest f, then the earliest created node (deterministic).
  using Entry = std::pair<double, int>;
  auto later = [](const Entry& x, const Entry& y) {
    return x.first != y.first ? x.first > y.first : x.second > y.second;
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(later)> open(later);
  open.push({0.0, 0});
  const Vec2 target = Target(p);
  std::set<std::pair<int, int>> expanded;
  Solution s;
  while (!open.empty()) {
    const int index = open.top().second;
    open.pop();
    ++s.expanded;
    const Node node = nodes[index];
    if (!node.done) {
      // Graph search: a cell is expanded once (the first time is the cheapest by f), so a
      // goal out of reach costs the cells within the depth limit, not 4^depth paths.
      if (!expanded.insert({node.at.x, node.at.y}).second) continue;
      if (static_cast<int>(expanded.size()) > p.max_expansions) return std::nullopt;
    }
    if (node.done) {
      for (int i = index; nodes[i].parent >= 0; i = nodes[i].parent) {
        s.operators.insert(s.operators.begin(), nodes[i].op);
        s.path.insert(s.path.begin(), nodes[i].at);
      }
      return s;
    }
    if (node.depth >= p.max_depth) continue;
    auto push = [&](Operator::Kind kind, const Cell& at, bool done, double h) {
      nodes.push_back(Node{at, node.depth + 1, index, {kind}, done});
      open.push({node.depth + 1 + h, static_cast<int>(nodes.size() - 1)});
    };
    // Terminal operators (h' = 0).
    if (p.goal == Goal::kPass && p.has_ball && LaneClear(p, node.at)) {
      push(Operator::Kind::kPass, node.at, true, 0);
    }
    if (p.goal == Goal::kReceive) push(Operator::Kind::kIntercept, node.at, true, 0);
    if (p.goal == Goal::kReachArea && p.area) {
      if (WellInside(*p.area, CellCentre(node.at, p.gridunit), p.reach_margin)) {
        nodes[index].done = true;  // already there: the empty remainder
        open.push({static_cast<double>(node.depth), index});
        continue;
      }
      if (!p.has_ball && node.depth == 0) {
        push(Operator::Kind::kGotoArea, CellOf(Centre(*p.area), p.gridunit), true, 0);
      }
    }
    // Moves.
    for (Operator::Kind k : {Operator::Kind::kNorth, Operator::Kind::kSouth, Operator::Kind::kEast,
                             Operator::Kind::kWest}) {
      const Cell next = Step(node.at, k);
      if (Occupied(p, next)) continue;
      const double d = (CellCentre(next, p.gridunit) - target).norm() / p.gridunit;
      const bool undo = node.parent >= 0 && Opposite(node.op.kind, k);
      const double h = ProximityHeuristic(p, next) + d * d + (undo ? kUndoCost : 0);
      push(k, next, false, h);
    }
  }
  return std::nullopt;
}

std::vector<plans::Action> Summarize(const Solution& s, const SearchProblem& p,
                                     const std::string& role, const std::string& receiver_role) {
  std::vector<plans::Action> out;
  auto add_point = [&](plans::Action* a, const Cell& c) {
    const Vec2 v = CellCentre(c, p.gridunit);
    a->args.push_back(plans::Arg::Number(v.x()));
    a->args.push_back(plans::Arg::Number(v.y()));
  };
  size_t i = 0;
  while (i < s.operators.size()) {
    const Operator::Kind k = s.operators[i].kind;
    if (k == Operator::Kind::kPass) {
      out.push_back(
          {"pass-ball", {plans::Arg::Symbol(role), plans::Arg::Symbol(receiver_role)}, {}});
      ++i;
    } else if (k == Operator::Kind::kIntercept) {
      out.push_back({"intercept-ball", {plans::Arg::Symbol(role)}, {}});
      ++i;
    } else if (k == Operator::Kind::kGotoArea) {
      plans::Action a{"goto-area-rel", {plans::Arg::Symbol(role)}, {}};
      for (const Vec2& c : *p.area) {
        a.args.push_back(plans::Arg::Number(c.x()));
        a.args.push_back(plans::Arg::Number(c.y()));
      }
      out.push_back(std::move(a));
      ++i;
    } else {
      // A run of moves: waypoints where the direction changes, and the end.
      plans::Action a{
          p.has_ball ? "dribble-ball-rel" : "goto-position-rel", {plans::Arg::Symbol(role)}, {}};
      auto is_move = [&](size_t x) { return s.operators[x].kind <= Operator::Kind::kWest; };
      size_t j = i;
      while (j < s.operators.size() && is_move(j)) {
        const bool end = j + 1 == s.operators.size() || !is_move(j + 1);
        const bool turn = !end && s.operators[j + 1].kind != s.operators[j].kind;
        if (end || (p.has_ball && turn)) add_point(&a, s.path[j]);
        ++j;
      }
      out.push_back(std::move(a));
      i = j;
    }
  }
  return out;
}

}  // namespace mural::agent
