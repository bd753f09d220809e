#include "plans/merge.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"

namespace mural::plans {
namespace {

// A number at two decimals. Values too large for an int64 of hundredths compare exactly.
int64_t Hundredths(double x) {
  const double r = std::round(x * 100.0);
  if (std::fabs(r) < 9.0e18) return static_cast<int64_t>(r);
  int64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}

void AppendInt(int64_t v, std::string* out) {
  char buf[sizeof v];
  std::memcpy(buf, &v, sizeof v);
  out->append(buf, sizeof v);
}

void AppendArgs(const std::vector<Arg>& args, std::string* out) {
  for (const Arg& a : args) {
    if (a.is_number()) {
      out->push_back('n');
      AppendInt(Hundredths(a.number), out);
    } else {
      out->push_back('s');
      out->append(a.symbol);
      out->push_back('\0');
    }
  }
}

// The identity of a case within one step, as bytes. The role comes first so that sorting
// keys groups cases by role.
std::string DedupKey(const Case& c) {
  std::string key;
  key.reserve(64 + 24 * c.action_sequence.size());
  key.append(c.role);
  key.push_back('\0');
  key.append(c.plan);
  key.push_back('\0');
  AppendInt(c.step, &key);
  AppendInt(Hundredths(c.gridunit), &key);
  AppendInt(Hundredths(c.rotation), &key);
  std::vector<GridCell> cells = c.opponent_constellation;
  std::sort(cells.begin(), cells.end());
  AppendInt(static_cast<int64_t>(cells.size()), &key);
  for (const GridCell& g : cells) {
    AppendInt(g.x, &key);
    AppendInt(g.y, &key);
  }
  for (const Action& a : c.action_sequence) {
    key.push_back('a');
    key.append(a.name);
    key.push_back('\0');
    AppendArgs(a.args, &key);
    key.push_back(')');
  }
  return key;
}

// A total order on exact values, used only to pick a representative among duplicates so
// that the choice does not depend on input order.
int CompareArgs(const std::vector<Arg>& a, const std::vector<Arg>& b) {
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i].kind != b[i].kind) return a[i].kind < b[i].kind ? -1 : 1;
    if (a[i].is_number()) {
      if (a[i].number != b[i].number) return a[i].number < b[i].number ? -1 : 1;
    } else if (int c = a[i].symbol.compare(b[i].symbol); c != 0) {
      return c;
    }
  }
  return a.size() == b.size() ? 0 : (a.size() < b.size() ? -1 : 1);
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
    if (int c = x.name.compare(y.name); c != 0) return c < 0;
    if (int c = CompareArgs(x.args, y.args); c != 0) return c < 0;
  }
  return a.action_sequence.size() < b.action_sequence.size();
}

// The plan without its knowledge: what every input to a merge must share.
bool SameSkeletonStep(const Step& a, const Step& b) {
  return a.number == b.number && a.goto_step == b.goto_step &&
         a.precondition == b.precondition && a.postcondition == b.postcondition;
}

}  // namespace

bool SameCase(const Case& a, const Case& b) { return DedupKey(a) == DedupKey(b); }

absl::StatusOr<Plan> MergePlans(const std::vector<const Plan*>& plans,
                                const std::vector<std::string>& names) {
  if (plans.empty()) return absl::InvalidArgumentError("merge needs at least one plan");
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
      return absl::InvalidArgumentError(absl::StrCat(name_of(i), " has another rotation-limit than ",
                                                     name_of(0)));
    }
    if (p.steps.size() != first.steps.size()) {
      return absl::InvalidArgumentError(absl::StrCat(name_of(i), " has ", p.steps.size(),
                                                     " steps, but ", name_of(0), " has ",
                                                     first.steps.size()));
    }
    for (size_t s = 0; s < p.steps.size(); ++s) {
      if (!SameSkeletonStep(p.steps[s], first.steps[s])) {
        return absl::InvalidArgumentError(absl::StrCat(
            name_of(i), " differs from ", name_of(0), " in step ", first.steps[s].number,
            " (its number, goto or conditions)"));
      }
    }
  }

  Plan merged;
  merged.name = first.name;
  merged.rotation_limit = first.rotation_limit;
  for (const Plan* p : plans) {
    merged.success += p->success;
    merged.failure += p->failure;
  }
  for (size_t s = 0; s < first.steps.size(); ++s) {
    Step step = first.steps[s];
    step.cases.clear();
    step.loc = {};
    size_t total = 0;
    for (const Plan* p : plans) total += p->steps[s].cases.size();
    absl::flat_hash_map<std::string, size_t> index;
    index.reserve(total);
    std::vector<std::pair<std::string, Case>> unique;
    for (const Plan* p : plans) {
      for (const Case& c : p->steps[s].cases) {
        std::string key = DedupKey(c);
        auto [it, inserted] = index.try_emplace(key, unique.size());
        if (inserted) {
          unique.emplace_back(std::move(key), c);
          unique.back().second.loc = {};
          continue;
        }
        Case& kept = unique[it->second].second;
        const int64_t success = kept.success + c.success;
        const int64_t failure = kept.failure + c.failure;
        if (ExactLess(c, kept)) {
          kept = c;
          kept.loc = {};
        }
        kept.success = success;
        kept.failure = failure;
      }
    }
    std::sort(unique.begin(), unique.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    step.cases.reserve(unique.size());
    for (auto& [key, c] : unique) step.cases.push_back(std::move(c));
    merged.steps.push_back(std::move(step));
  }
  return merged;
}

}  // namespace mural::plans
