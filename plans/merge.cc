#include "plans/merge.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <optional>
#include <type_traits>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace mural::plans {
namespace {

// --- Identity at two decimals -------------------------------------------------------------

// A number at two decimals, as an integral double: exact, monotonic, no overflow.
double Rounded(double x) {
  const double r = std::round(x * 100.0);
  return r == 0 ? 0.0 : r;  // one zero
}

template <typename T>
int Three(const T& a, const T& b) {
  return a < b ? -1 : (b < a ? 1 : 0);
}

int CompareRounded(double a, double b) { return Three(Rounded(a), Rounded(b)); }

int CompareStrings(const std::string& a, const std::string& b) {
  const int c = a.compare(b);
  return c < 0 ? -1 : (c > 0 ? 1 : 0);
}

// A constellation is a set of cells: compare sorted copies, on the stack for the usual
// handful of opponents.
class SortedCells {
 public:
  explicit SortedCells(const std::vector<GridCell>& cells) : n_(cells.size()) {
    if (n_ <= std::size(small_)) {
      std::copy(cells.begin(), cells.end(), small_);
      data_ = small_;
    } else {
      large_ = cells;
      data_ = large_.data();
    }
    std::sort(data_, data_ + n_);
  }
  const GridCell* begin() const { return data_; }
  const GridCell* end() const { return data_ + n_; }

 private:
  size_t n_;
  GridCell small_[12];
  std::vector<GridCell> large_;
  GridCell* data_;
};

int CompareConstellations(const std::vector<GridCell>& a, const std::vector<GridCell>& b) {
  if (a.size() != b.size()) return Three(a.size(), b.size());
  if (a == b) return 0;  // the common case: same cells in the same order
  SortedCells sa(a), sb(b);
  const auto order =
      std::lexicographical_compare_three_way(sa.begin(), sa.end(), sb.begin(), sb.end());
  return order < 0 ? -1 : (order > 0 ? 1 : 0);
}

int CompareArgsRounded(const std::vector<Arg>& a, const std::vector<Arg>& b) {
  if (a.size() != b.size()) return Three(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].kind != b[i].kind) return Three(a[i].kind, b[i].kind);
    const int c = a[i].is_number() ? CompareRounded(a[i].number, b[i].number)
                                   : CompareStrings(a[i].symbol, b[i].symbol);
    if (c != 0) return c;
  }
  return 0;
}

// Three-way comparison of the identity of two cases (§6.1 item 3): 0 means duplicates.
int CompareIdentity(const Case& a, const Case& b) {
  if (int c = CompareStrings(a.role, b.role)) return c;
  if (int c = CompareStrings(a.plan, b.plan)) return c;
  if (int c = Three(a.step, b.step)) return c;
  if (int c = CompareRounded(a.gridunit, b.gridunit)) return c;
  if (int c = CompareRounded(a.rotation, b.rotation)) return c;
  if (int c = CompareConstellations(a.opponent_constellation, b.opponent_constellation)) return c;
  if (int c = Three(a.action_sequence.size(), b.action_sequence.size())) return c;
  for (size_t i = 0; i < a.action_sequence.size(); ++i) {
    const Action& x = a.action_sequence[i];
    const Action& y = b.action_sequence[i];
    if (int c = CompareStrings(x.name, y.name)) return c;
    if (int c = CompareArgsRounded(x.args, y.args)) return c;
  }
  return 0;
}

// A stable 64-bit fingerprint of a case's identity: equal for duplicates, and the same on
// every machine and run (unlike absl::Hash, which is seeded per process), because it
// also orders the merged cases. Collisions only cost a comparison: equality is always
// confirmed with CompareIdentity.
class Fingerprint {
 public:
  void Add(uint64_t v) {
    h_ ^= v + 0x9e3779b97f4a7c15ULL + (h_ << 6) + (h_ >> 2);
    h_ *= 0xff51afd7ed558ccdULL;
    h_ ^= h_ >> 32;
  }
  void AddNumber(double x) {
    const double r = Rounded(x);
    uint64_t bits;
    std::memcpy(&bits, &r, sizeof bits);
    Add(bits);
  }
  void AddString(const std::string& s) {
    size_t i = 0;
    for (; i + 8 <= s.size(); i += 8) {
      uint64_t chunk;
      std::memcpy(&chunk, s.data() + i, 8);
      Add(chunk);
    }
    uint64_t tail = 0;
    std::memcpy(&tail, s.data() + i, s.size() - i);
    Add(tail ^ (uint64_t{s.size()} << 56));
  }
  uint64_t Finish() const { return Finalize(h_); }

  // splitmix64's finalizer.
  static uint64_t Finalize(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

 private:
  uint64_t h_ = 0x243f6a8885a308d3ULL;
};

uint64_t CaseFingerprint(const Case& c) {
  Fingerprint f;
  f.AddString(c.role);
  f.AddString(c.plan);
  f.Add(static_cast<uint64_t>(c.step));
  f.AddNumber(c.gridunit);
  f.AddNumber(c.rotation);
  // Order-independent: a sum of per-cell hashes.
  uint64_t cells = 0;
  for (const GridCell& g : c.opponent_constellation) {
    cells += Fingerprint::Finalize((uint64_t{static_cast<uint32_t>(g.x)} << 32) ^
                                   static_cast<uint32_t>(g.y));
  }
  f.Add(cells);
  f.Add(c.opponent_constellation.size());
  for (const Action& a : c.action_sequence) {
    f.AddString(a.name);
    for (const Arg& arg : a.args) {
      if (arg.is_number()) {
        f.AddNumber(arg.number);
      } else {
        f.AddString(arg.symbol);
      }
    }
    f.Add(a.args.size());
  }
  return f.Finish();
}

// The case as the generalized merge identifies it (§6.1 item 3): every point argument that
// search chose (dribble-ball waypoints, goto-position's point) at the centre of its
// `grid`-metre cell, and a waypoint in the cell of the one before it dropped. Only identity
// uses it; the merged case keeps a real member's exact values.
Case CellKey(const Case& c, double grid) {
  Case key = c;
  auto centre = [grid](double v) { return (std::floor(v / grid) + 0.5) * grid; };
  for (Action& a : key.action_sequence) {
    const bool waypoints = a.name == "dribble-ball-rel" || a.name == "dribble-ball-abs";
    const bool point = a.name == "goto-position-rel" || a.name == "goto-position-abs";
    if (!waypoints && !point) continue;
    // args[0] is the role; then x y pairs.
    std::vector<Arg> out(a.args.begin(), a.args.begin() + std::min<size_t>(1, a.args.size()));
    for (size_t i = 1; i + 1 < a.args.size(); i += 2) {
      if (!a.args[i].is_number() || !a.args[i + 1].is_number()) {
        out.push_back(a.args[i]);
        out.push_back(a.args[i + 1]);
        continue;
      }
      const double x = centre(a.args[i].number), y = centre(a.args[i + 1].number);
      const size_t n = out.size();
      if (n >= 3 && out[n - 2].is_number() && out[n - 1].is_number() && out[n - 2].number == x &&
          out[n - 1].number == y) {
        continue;  // the same cell as the waypoint before
      }
      out.push_back(Arg::Number(x));
      out.push_back(Arg::Number(y));
    }
    if (a.args.size() % 2 == 0 && a.args.size() > 1) out.push_back(a.args.back());
    a.args = std::move(out);
  }
  return key;
}

// --- Representative choice -----------------------------------------------------------------

// A total order on exact values, used only to pick a representative among duplicates so
// that the choice does not depend on input order.
int CompareArgsExact(const std::vector<Arg>& a, const std::vector<Arg>& b) {
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i].kind != b[i].kind) return Three(a[i].kind, b[i].kind);
    const int c = a[i].is_number() ? Three(a[i].number, b[i].number)
                                   : CompareStrings(a[i].symbol, b[i].symbol);
    if (c != 0) return c;
  }
  return Three(a.size(), b.size());
}

bool ExactLess(const Case& a, const Case& b) {
  if (a.gridunit != b.gridunit) return a.gridunit < b.gridunit;
  if (a.rotation != b.rotation) return a.rotation < b.rotation;
  if (a.opponent_constellation != b.opponent_constellation) {
    return a.opponent_constellation < b.opponent_constellation;
  }
  for (size_t i = 0; i < std::min(a.action_sequence.size(), b.action_sequence.size()); ++i) {
    const Action& x = a.action_sequence[i];
    const Action& y = b.action_sequence[i];
    if (int c = CompareStrings(x.name, y.name)) return c < 0;
    if (int c = CompareArgsExact(x.args, y.args)) return c < 0;
  }
  return a.action_sequence.size() < b.action_sequence.size();
}

// The plan without its knowledge: what every input to a merge must share.
bool SameSkeletonStep(const Step& a, const Step& b) {
  return a.number == b.number && a.goto_step == b.goto_step && a.precondition == b.precondition &&
         a.postcondition == b.postcondition;
}

absl::Status CheckSkeletons(const std::vector<const Plan*>& plans,
                            const std::vector<std::string>& names) {
  auto name_of = [&](size_t i) {
    return i < names.size() ? names[i] : absl::StrCat("input ", i + 1);
  };
  const Plan& first = *plans[0];
  for (size_t i = 1; i < plans.size(); ++i) {
    const Plan& p = *plans[i];
    if (p.name != first.name) {
      return absl::InvalidArgumentError(absl::StrCat(name_of(i), " is plan ", p.name, ", but ",
                                                     name_of(0), " is plan ", first.name));
    }
    if (p.rotation_limit != first.rotation_limit) {
      return absl::InvalidArgumentError(
          absl::StrCat(name_of(i), " has another rotation-limit than ", name_of(0)));
    }
    if (p.steps.size() != first.steps.size()) {
      return absl::InvalidArgumentError(absl::StrCat(name_of(i), " has ", p.steps.size(),
                                                     " steps, but ", name_of(0), " has ",
                                                     first.steps.size()));
    }
    for (size_t s = 0; s < p.steps.size(); ++s) {
      if (!SameSkeletonStep(p.steps[s], first.steps[s])) {
        return absl::InvalidArgumentError(absl::StrCat(name_of(i), " differs from ", name_of(0),
                                                       " in step ", first.steps[s].number,
                                                       " (its number, goto or conditions)"));
      }
    }
  }
  return absl::OkStatus();
}

// --- The merge -----------------------------------------------------------------------------

// Groups one step's cases from every input: one group per distinct case, with its
// fingerprint, representative and summed counts. Reused from step to step, so the groups'
// storage is too. Not copyable: the index's hash and equality point back at it.
template <typename CaseT>
class CaseGrouper {
 public:
  struct Group {
    uint64_t fingerprint;
    uint32_t role_rank;  // the role's position in the step, so sorting reads no strings
    CaseT* representative;
    int64_t success;
    int64_t failure;
    std::optional<Case> key;  // a generalized merge's CellKey of the first member
    // What the group's identity is compared by.
    const Case& identity() const { return key ? *key : *representative; }
  };

  CaseGrouper() = default;
  CaseGrouper(const CaseGrouper&) = delete;
  CaseGrouper& operator=(const CaseGrouper&) = delete;

  // Starts a step with `total` cases in all, whose roles rank in the order of `roles`;
  // `grid` > 0 identifies cases by their CellKey.
  void Start(size_t total, std::vector<std::string> roles, double grid) {
    grid_ = grid;
    groups_.clear();
    groups_.reserve(total);
    index_ = Index(total, Hash{this}, Eq{this});
    roles_ = std::move(roles);
  }

  // Adds `c` to its group (a new one for a new case); the representative is the least
  // duplicate in ExactLess, whatever the input order.
  void Add(CaseT& c) {
    probe_ = Group{0, 0, &c, c.success, c.failure, std::nullopt};
    if (grid_ > 0) probe_.key = CellKey(c, grid_);
    probe_.fingerprint = CaseFingerprint(probe_.identity());
    auto it = index_.find(kProbe);
    if (it == index_.end()) {
      probe_.role_rank = RankOf(c.role);
      groups_.push_back(probe_);
      index_.insert(static_cast<uint32_t>(groups_.size() - 1));
      return;
    }
    Group& g = groups_[*it];
    g.success += c.success;
    g.failure += c.failure;
    if (ExactLess(c, *g.representative)) g.representative = &c;
  }

  // The groups in canonical order: by role (in the step's order), then by fingerprint
  // (stable across runs and machines), then by content for the vanishingly rare equal
  // fingerprints.
  const std::vector<Group>& Sorted() {
    std::sort(groups_.begin(), groups_.end(), [](const Group& a, const Group& b) {
      if (a.role_rank != b.role_rank) return a.role_rank < b.role_rank;
      if (a.fingerprint != b.fingerprint) return a.fingerprint < b.fingerprint;
      return CompareIdentity(a.identity(), b.identity()) < 0;
    });
    return groups_;
  }

 private:
  // The index holds positions in `groups_`; hashing and equality look through them, so a
  // probe for a new case is the position kProbe with the case parked in `probe_`.
  static constexpr uint32_t kProbe = ~uint32_t{0};
  const Group& At(uint32_t i) const { return i == kProbe ? probe_ : groups_[i]; }
  struct Hash {
    const CaseGrouper* grouper;
    size_t operator()(uint32_t i) const { return grouper->At(i).fingerprint; }
  };
  struct Eq {
    const CaseGrouper* grouper;
    bool operator()(uint32_t a, uint32_t b) const {
      const Group& x = grouper->At(a);
      const Group& y = grouper->At(b);
      return x.fingerprint == y.fingerprint && CompareIdentity(x.identity(), y.identity()) == 0;
    }
  };
  using Index = absl::flat_hash_set<uint32_t, Hash, Eq>;

  uint32_t RankOf(const std::string& role) const {
    auto it = std::find(roles_.begin(), roles_.end(), role);
    return static_cast<uint32_t>(it - roles_.begin());  // unknown roles (unvalidated) last
  }

  double grid_ = 0;
  std::vector<Group> groups_;
  Group probe_{};
  Index index_{0, Hash{this}, Eq{this}};
  std::vector<std::string> roles_;
};

// The merged plan's step `s`: the first input's skeleton with the distinct cases of all
// inputs, each with the summed counts of its duplicates.
template <typename PlanT, typename CaseT, typename Take>
Step MergeStep(const std::vector<PlanT*>& plans, size_t s, CaseGrouper<CaseT>& grouper, Take& take,
               double grid) {
  const Step& first = plans[0]->steps[s];
  Step step = first;
  step.cases.clear();
  step.loc = {};
  size_t total = 0;
  for (const PlanT* p : plans) total += p->steps[s].cases.size();
  grouper.Start(total, first.Roles(), grid);
  for (PlanT* p : plans) {
    for (CaseT& c : p->steps[s].cases) grouper.Add(c);
  }
  const auto& groups = grouper.Sorted();
  step.cases.reserve(groups.size());
  for (const auto& g : groups) {
    Case& c = step.cases.emplace_back(take(g.representative));
    c.success = g.success;
    c.failure = g.failure;
    c.loc = {};
  }
  return step;
}

// Shared by both overloads. `PlanT` is `const Plan` (inputs are copied from) or `Plan`
// (owned inputs; `take` moves each representative out, which is safe because each is
// taken exactly once and the inputs are not read afterwards).
template <typename PlanT, typename Take>
absl::StatusOr<Plan> MergeImpl(const std::vector<PlanT*>& plans,
                               const std::vector<std::string>& names, const MergeOptions& options,
                               Take take) {
  using CaseT = std::conditional_t<std::is_const_v<PlanT>, const Case, Case>;
  if (plans.empty()) return absl::InvalidArgumentError("merge needs at least one plan");
  const double grid = options.generalize_grid;
  if (!std::isfinite(grid) || grid < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "a generalization grid must be 0 (off) or a positive number of metres, not ", grid));
  }
  {
    std::vector<const Plan*> views(plans.begin(), plans.end());
    MURAL_RETURN_IF_ERROR(CheckSkeletons(views, names));
  }
  const Plan& first = *plans[0];
  Plan merged;
  merged.name = first.name;
  merged.rotation_limit = first.rotation_limit;
  for (const PlanT* p : plans) {
    merged.success += p->success;
    merged.failure += p->failure;
  }
  CaseGrouper<CaseT> grouper;
  merged.steps.reserve(first.steps.size());
  for (size_t s = 0; s < first.steps.size(); ++s) {
    merged.steps.push_back(MergeStep(plans, s, grouper, take, grid));
  }
  return merged;
}

}  // namespace

bool SameCase(const Case& a, const Case& b) { return CompareIdentity(a, b) == 0; }

absl::StatusOr<Plan> MergePlans(const std::vector<const Plan*>& plans,
                                const std::vector<std::string>& names,
                                const MergeOptions& options) {
  return MergeImpl(plans, names, options, [](const Case* c) { return *c; });
}

absl::StatusOr<Plan> MergeOwnedPlans(std::vector<Plan>&& plans,
                                     const std::vector<std::string>& names,
                                     const MergeOptions& options) {
  std::vector<Plan*> owned;
  owned.reserve(plans.size());
  for (Plan& p : plans) owned.push_back(&p);
  return MergeImpl(owned, names, options, [](Case* c) { return std::move(*c); });
}

}  // namespace mural::plans
