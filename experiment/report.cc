#include "experiment/report.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/json.h"
#include "plans/printer.h"

namespace mural::experiment {
namespace {

constexpr const char* kModes[] = {"rl", "retrieval", "search"};
struct Comparison {
  const char* name;
  const char* a;
  const char* b;
};
constexpr Comparison kComparisons[] = {{"RL vs Retrieval", "rl", "retrieval"},
                                       {"RL vs Search", "rl", "search"},
                                       {"Retrieval vs Search", "retrieval", "search"}};

std::vector<double> Outcomes(const std::vector<TrialResult>& results, size_t n) {
  std::vector<double> out;
  for (size_t i = 0; i < n && i < results.size(); ++i) out.push_back(results[i].success ? 1 : 0);
  return out;
}

std::string Rate(const std::map<std::string, std::map<int, double>>& m, const std::string& mode,
                 int k) {
  auto it = m.find(mode);
  if (it == m.end()) return "";
  auto jt = it->second.find(k);
  return jt == it->second.end() ? "" : absl::StrFormat("%.3f", jt->second);
}

// RL's running success rate after each trial (§5.3).
std::vector<double> RunningRates(const std::vector<TrialResult>& results) {
  std::vector<double> curve;
  int successes = 0;
  for (const TrialResult& t : results) {
    successes += t.success;
    curve.push_back(static_cast<double>(successes) / static_cast<double>(curve.size() + 1));
  }
  return curve;
}

std::vector<double> Last100(const std::vector<double>& curve) {
  return {curve.end() - std::min<size_t>(100, curve.size()), curve.end()};
}

}  // namespace

Report BuildReport(const Experiment& e, const ExperimentRun& run) {
  Report r;
  r.plan = e.plan.name;
  r.spec = e.spec.name();
  r.generalize_grid = e.spec.generalize_grid();
  r.opponents.assign(e.spec.opponent_counts().begin(), e.spec.opponent_counts().end());
  r.dissertation = DissertationResultsFor(e.plan.name);
  for (Phase p : kPhases) {
    int n = 0;
    if (auto it = run.results.find(p); it != run.results.end()) {
      for (const auto& [k, results] : it->second) n += static_cast<int>(results.size());
    }
    r.trials[PhaseName(p)] = n;
  }
  auto results = [&](Phase p, int k) -> const std::vector<TrialResult>& {
    static const std::vector<TrialResult> kNone;
    auto it = run.results.find(p);
    if (it == run.results.end()) return kNone;
    auto jt = it->second.find(k);
    return jt == it->second.end() ? kNone : jt->second;
  };
  for (int k : r.opponents) {
    for (Phase p : {Phase::PHASE_RETRIEVAL, Phase::PHASE_SEARCH}) {
      const std::vector<double> x = Outcomes(results(p, k), results(p, k).size());
      r.success_rate[PhaseName(p)][k] = Mean(x);
    }
    std::vector<double>& curve = r.rl_curves[k];
    curve = RunningRates(results(Phase::PHASE_RL, k));
    const std::vector<double> last = Last100(curve);
    r.rl_last100_mean[k] = Mean(last);
    r.rl_last100_std[k] = SampleStdDev(last);
    r.success_rate["rl"][k] = Mean(last);
  }
  // Why roles failed, per phase and opponent count.
  for (Phase p : kPhases) {
    for (int k : r.opponents) {
      std::map<std::string, int>& reasons = r.failures[PhaseName(p)][k];
      for (const TrialResult& t : results(p, k)) {
        for (const AgentResult& a : t.agents) {
          if (a.success) continue;
          const std::string key = ReasonKey(a.failure);
          ++reasons[key.empty() ? "unknown" : key];
        }
      }
    }
  }
  // Cases per step and role of the merged plan, every role of the step listed.
  int position = 0;
  for (const plans::Step& step : run.merged.steps) {
    if (step.is_goto()) continue;
    ++position;
    for (const plans::RolePerspective& role : step.precondition.roles) {
      const int count = static_cast<int>(
          std::count_if(step.cases.begin(), step.cases.end(),
                        [&](const plans::Case& c) { return c.role == role.role; }));
      r.cases.push_back({step.number, position, role.role, count});
    }
  }
  // Overall: the per-count rates paired (df = counts - 1).
  for (const Comparison& c : kComparisons) {
    std::vector<double> a, b;
    for (int k : r.opponents) {
      a.push_back(r.success_rate[c.a][k]);
      b.push_back(r.success_rate[c.b][k]);
    }
    if (absl::StatusOr<TTest> t = PairedTTest(a, b); t.ok()) {
      r.t_tests.push_back({c.name, "all", *t});
    }
  }
  // Per count: the test scenarios paired trial by trial (RL's first trials run the same
  // test scenarios as retrieval and search).
  for (int k : r.opponents) {
    const std::map<std::string, const std::vector<TrialResult>*> by_mode = {
        {"rl", &results(Phase::PHASE_RL, k)},
        {"retrieval", &results(Phase::PHASE_RETRIEVAL, k)},
        {"search", &results(Phase::PHASE_SEARCH, k)}};
    for (const Comparison& c : kComparisons) {
      // Each pair of modes over the scenarios both ran (RL may run fewer than the test set).
      const size_t n = std::min(by_mode.at(c.a)->size(), by_mode.at(c.b)->size());
      absl::StatusOr<TTest> t =
          PairedTTest(Outcomes(*by_mode.at(c.a), n), Outcomes(*by_mode.at(c.b), n));
      if (t.ok()) r.t_tests.push_back({c.name, absl::StrCat(k), *t});
    }
  }
  // §6.1 item 2: the pipeline, then each refinement round; the last round's retrieval and
  // RL against the pipeline's, the per-count rates paired.
  if (!run.refinements.empty()) {
    Report::Round zero;
    zero.cases = static_cast<int>(run.merged.CaseCount());
    zero.retrieval = r.success_rate["retrieval"];
    zero.rl = r.success_rate["rl"];
    r.refinement.push_back(zero);
    for (size_t i = 0; i < run.refinements.size(); ++i) {
      const ExperimentRun::Refinement& f = run.refinements[i];
      Report::Round row;
      row.round = static_cast<int>(i + 1);
      row.cases = static_cast<int>(f.merged.CaseCount());
      for (int k : r.opponents) {
        row.retrained += static_cast<int>(f.retrained.at(k).size());
        for (const TrialResult& t : f.results.at(Phase::PHASE_TRAIN).at(k))
          row.successful += t.success;
        const std::vector<TrialResult>& got = f.results.at(Phase::PHASE_RETRIEVAL).at(k);
        row.retrieval[k] = Mean(Outcomes(got, got.size()));
        row.rl[k] = Mean(Last100(RunningRates(f.results.at(Phase::PHASE_RL).at(k))));
      }
      r.refinement.push_back(row);
    }
    const Report::Round& last = r.refinement.back();
    const struct {
      const char* name;
      const std::map<int, double>& a;
      const std::map<int, double>& b;
    } kRefined[] = {{"Refined retrieval vs Retrieval", last.retrieval, zero.retrieval},
                    {"Refined RL vs RL", last.rl, zero.rl},
                    {"Refined retrieval vs RL", last.retrieval, zero.rl}};
    for (const auto& c : kRefined) {
      std::vector<double> a, b;
      for (int k : r.opponents) {
        a.push_back(c.a.at(k));
        b.push_back(c.b.at(k));
      }
      if (absl::StatusOr<TTest> t = PairedTTest(a, b); t.ok()) {
        r.t_tests.push_back({c.name, "all", *t});
      }
    }
  }
  return r;
}

std::string ReportJson(const Report& r) {
  // Keys are strings in JSON: opponent counts become "1".."5".
  auto by_count = [](const std::map<int, double>& m) {
    Json o = Json::Object();
    for (const auto& [k, v] : m) o.Add(absl::StrCat(k), Json::Number(v));
    return o;
  };
  Json root = Json::Object();
  root.Add("plan", Json::String(r.plan)).Add("spec", Json::String(r.spec));
  Json trials = Json::Object();
  for (const auto& [phase, n] : r.trials) trials.Add(phase, Json::Int(n));
  root.Add("trials", std::move(trials));
  Json rates = Json::Object();
  for (const char* mode : kModes) {
    auto it = r.success_rate.find(mode);
    rates.Add(mode, it == r.success_rate.end() ? Json::Object() : by_count(it->second));
  }
  root.Add("success_rate", std::move(rates));
  Json last100 = Json::Object();
  for (int k : r.opponents) {
    last100.Add(absl::StrCat(k), Json::Object()
                                     .Add("mean", Json::Number(r.rl_last100_mean.at(k)))
                                     .Add("std", Json::Number(r.rl_last100_std.at(k))));
  }
  root.Add("rl_last100", std::move(last100));
  Json cases = Json::Array();
  for (const Report::Cases& c : r.cases) {
    cases.Push(Json::Object()
                   .Add("step", Json::Int(c.step))
                   .Add("position", Json::Int(c.position))
                   .Add("role", Json::String(c.role))
                   .Add("count", Json::Int(c.count)));
  }
  root.Add("cases", std::move(cases));
  // Only when set, so a plain run's report stays as it was.
  if (r.generalize_grid > 0) root.Add("generalize_grid", Json::Number(r.generalize_grid));
  Json tests = Json::Array();
  for (const Report::Test& t : r.t_tests) {
    tests.Push(Json::Object()
                   .Add("comparison", Json::String(t.comparison))
                   .Add("opponents", Json::String(t.opponents))
                   .Add("n", Json::Int(t.test.n))
                   .Add("t", Json::Number(t.test.t))
                   .Add("p", Json::Number(t.test.p)));
  }
  root.Add("t_tests", std::move(tests));
  Json failures = Json::Object();
  for (const auto& [phase, by_count] : r.failures) {
    Json counts = Json::Object();
    for (const auto& [k, reasons] : by_count) {
      Json o = Json::Object();
      for (const auto& [reason, n] : reasons) o.Add(reason, Json::Int(n));
      counts.Add(absl::StrCat(k), std::move(o));
    }
    failures.Add(phase, std::move(counts));
  }
  root.Add("failure_reasons", std::move(failures));
  if (!r.refinement.empty()) {  // only then, so a plain run's report stays as it was
    Json rounds = Json::Array();
    for (const Report::Round& row : r.refinement) {
      rounds.Push(Json::Object()
                      .Add("round", Json::Int(row.round))
                      .Add("retrained", Json::Int(row.retrained))
                      .Add("successful", Json::Int(row.successful))
                      .Add("cases", Json::Int(row.cases))
                      .Add("retrieval", by_count(row.retrieval))
                      .Add("rl", by_count(row.rl)));
    }
    root.Add("refinement", std::move(rounds));
  }
  if (r.dissertation) {
    Json theirs = Json::Object();
    for (const auto& [mode, v] : r.dissertation->success_rate) theirs.Add(mode, by_count(v));
    root.Add("dissertation_success_rate", std::move(theirs));
  }
  return root.Dump(JsonStyle::Report()) + "\n";
}

std::string ReportMarkdown(const Report& r) {
  std::string out = absl::StrCat("# ", r.plan, " (spec ", r.spec, ")\n\nTrials run:");
  for (const auto& [phase, n] : r.trials) absl::StrAppend(&out, " ", phase, " ", n, ";");
  out.back() = '\n';
  const bool ref = r.dissertation.has_value();
  absl::StrAppend(&out, "\n## Cases per step and role (Tables 5.2-5.5)\n\n",
                  ref ? "| step | role | cases | dissertation |\n|---|---|---|---|\n"
                      : "| step | role | cases |\n|---|---|---|\n");
  for (const Report::Cases& c : r.cases) {
    absl::StrAppend(&out, "| ", c.step, " | ", c.role, " | ", c.count, " |");
    if (ref) {
      auto it = r.dissertation->cases.find({c.position, c.role});
      absl::StrAppend(&out, " ", it == r.dissertation->cases.end() ? "" : absl::StrCat(it->second),
                      " |");
    }
    out += "\n";
  }
  if (r.generalize_grid > 0) {
    absl::StrAppend(
        &out, "\nMerged with generalized arguments (§6.1 item 3): dribble waypoints and ",
        "goto-position points in the same ", r.generalize_grid, " m cells count as duplicates.\n");
  }
  absl::StrAppend(&out, "\n## Success rates (Tables 5.6/5.10/5.14/5.18)\n\n",
                  ref ? "Ours, and in brackets the dissertation's.\n\n" : "", "| mode |");
  for (int k : r.opponents) absl::StrAppend(&out, " ", k, " opp |");
  out += "\n|---|";
  for (size_t i = 0; i < r.opponents.size(); ++i) out += "---|";
  out += "\n";
  for (const char* mode : kModes) {
    absl::StrAppend(&out, "| ", mode, " |");
    for (int k : r.opponents) {
      absl::StrAppend(&out, " ", Rate(r.success_rate, mode, k));
      if (ref) absl::StrAppend(&out, " (", Rate(r.dissertation->success_rate, mode, k), ")");
      out += " |";
    }
    out += "\n";
  }
  absl::StrAppend(&out, "\n## RL: the last 100 running success rates (Table 5.7 and peers)\n\n",
                  "| | ");
  for (int k : r.opponents) absl::StrAppend(&out, k, " opp | ");
  out += "\n|---|";
  for (size_t i = 0; i < r.opponents.size(); ++i) out += "---|";
  out += "\n| mean |";
  for (int k : r.opponents)
    absl::StrAppend(&out, absl::StrFormat(" %.3f |", r.rl_last100_mean.at(k)));
  out += "\n| std. dev. |";
  for (int k : r.opponents)
    absl::StrAppend(&out, absl::StrFormat(" %.3f |", r.rl_last100_std.at(k)));
  if (!r.refinement.empty()) {
    absl::StrAppend(
        &out, "\n\n## Refinement (§6.1 item 2)\n\n",
        "Round 0 is the pipeline above. Each round trains on the round before's test "
        "scenarios where retrieval failed, merges the new cases into its plan, and "
        "applies it to a fresh test set.\n\n| round | retrained | successful | cases |");
    for (int k : r.opponents) absl::StrAppend(&out, " retrieval ", k, " |");
    for (int k : r.opponents) absl::StrAppend(&out, " rl ", k, " |");
    out += "\n|---|---|---|---|";
    for (size_t i = 0; i < 2 * r.opponents.size(); ++i) out += "---|";
    for (const Report::Round& row : r.refinement) {
      absl::StrAppend(&out, "\n| ", row.round, " | ", row.retrained, " | ", row.successful, " | ",
                      row.cases, " |");
      for (int k : r.opponents)
        absl::StrAppend(&out, absl::StrFormat(" %.3f |", row.retrieval.at(k)));
      for (int k : r.opponents) absl::StrAppend(&out, absl::StrFormat(" %.3f |", row.rl.at(k)));
    }
  }
  absl::StrAppend(&out, "\n\n## Paired t-tests (Tables 5.8 and 5.9 and peers)\n\n",
                  "\"all\" pairs the per-opponent success rates; a count pairs the test trials "
                  "one by one.\n\n| opponents | pairs | comparison | t | p | 95% |\n"
                  "|---|---|---|---|---|---|\n");
  for (const Report::Test& t : r.t_tests) {
    absl::StrAppend(&out, "| ", t.opponents, " | ", t.test.n, " | ", t.comparison, " | ",
                    std::isfinite(t.test.t) ? absl::StrFormat("%.3f", t.test.t) : "inf", " | ",
                    absl::StrFormat("%.3f", t.test.p), " | ", t.test.p < 0.05 ? "yes" : "no",
                    " |\n");
  }
  // The reasons as columns, in the order a plan fails: binding, waiting, planning, acting.
  static const FailureReason kReasons[] = {
      mural::v1::FAILURE_REASON_ROLE_NEVER_BOUND,   mural::v1::FAILURE_REASON_PRECONDITION_TIMEOUT,
      mural::v1::FAILURE_REASON_NO_SEARCH_SOLUTION, mural::v1::FAILURE_REASON_POSTCONDITION_TIMEOUT,
      mural::v1::FAILURE_REASON_BALL_LOST,          mural::v1::FAILURE_REASON_CYCLE_LIMIT};
  bool unknown = false;
  for (const auto& [phase, by_count] : r.failures) {
    for (const auto& [k, reasons] : by_count) unknown |= reasons.contains("unknown");
  }
  absl::StrAppend(&out, "\n## Why roles failed\n\n",
                  "Each failed role of each trial, by the reason its agent gave.\n\n",
                  "| phase | opp |");
  for (FailureReason reason : kReasons) absl::StrAppend(&out, " ", ReasonText(reason), " |");
  if (unknown) out += " unknown |";
  out += "\n|---|---|";
  for (size_t i = 0; i < std::size(kReasons) + (unknown ? 1 : 0); ++i) out += "---|";
  out += "\n";
  for (Phase p : kPhases) {
    auto it = r.failures.find(PhaseName(p));
    if (it == r.failures.end()) continue;
    for (const auto& by_count : it->second) {
      // Named, not a structured binding: the lambda below captures it (clang 14 refuses
      // to capture a binding).
      const std::map<std::string, int>& reasons = by_count.second;
      absl::StrAppend(&out, "| ", PhaseName(p), " | ", by_count.first, " |");
      auto count = [&](const std::string& key) {
        auto jt = reasons.find(key);
        return jt == reasons.end() ? 0 : jt->second;
      };
      for (FailureReason reason : kReasons)
        absl::StrAppend(&out, " ", count(ReasonKey(reason)), " |");
      if (unknown) absl::StrAppend(&out, " ", count("unknown"), " |");
      out += "\n";
    }
  }
  absl::StrAppend(&out, "\nRunning RL success curves: curves.svg.\n");
  return out;
}

std::string CurvesSvg(const Report& r) {
  constexpr int kW = 720, kH = 420, kLeft = 60, kRight = 140, kTop = 40, kBottom = 50;
  constexpr const char* kColours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e"};
  const int pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  size_t n = 1;
  for (const auto& [k, c] : r.rl_curves) n = std::max(n, c.size());
  std::string out = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
      "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n"
      "<text x=\"%d\" y=\"22\" font-size=\"15\">%s: running RL success rate per opponent "
      "count</text>\n",
      kW, kH, kW, kH, kW, kH, kLeft, r.plan);
  // Axes, with grid lines every 0.2 and the trial count at the end.
  for (int i = 0; i <= 5; ++i) {
    const double y = kTop + ph * (1 - i / 5.0);
    absl::StrAppend(&out, absl::StrFormat("<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" "
                                          "stroke=\"#ddd\"/>\n<text x=\"%d\" y=\"%.1f\" "
                                          "text-anchor=\"end\">%.1f</text>\n",
                                          kLeft, y, kLeft + pw, y, kLeft - 6, y + 4, i / 5.0));
  }
  absl::StrAppend(
      &out, absl::StrFormat(
                "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"black\"/>\n"
                "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"black\"/>\n"
                "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">RL trials run (of %d)</text>\n"
                "<text x=\"%d\" y=\"%d\">0</text><text x=\"%d\" y=\"%d\" "
                "text-anchor=\"end\">%d</text>\n"
                "<text x=\"16\" y=\"%d\" transform=\"rotate(-90 16 %d)\" "
                "text-anchor=\"middle\">success rate so far</text>\n",
                kLeft, kTop + ph, kLeft + pw, kTop + ph, kLeft, kTop, kLeft, kTop + ph,
                kLeft + pw / 2, kH - 12, static_cast<int>(n), kLeft, kTop + ph + 16, kLeft + pw,
                kTop + ph + 16, static_cast<int>(n), kTop + ph / 2, kTop + ph / 2));
  int line = 0;
  for (const auto& [k, curve] : r.rl_curves) {
    const char* colour = kColours[line % 5];
    std::string points;
    // At most ~1 point per pixel column.
    const size_t stride = std::max<size_t>(1, curve.size() / pw);
    for (size_t i = 0; i < curve.size(); i += stride) {
      const double x = kLeft + pw * (n > 1 ? static_cast<double>(i) / (n - 1) : 0.0);
      const double y = kTop + ph * (1 - curve[i]);
      absl::StrAppend(&points, absl::StrFormat("%.1f,%.1f ", x, y));
    }
    if (!curve.empty()) {
      const double x = kLeft + pw * (n > 1 ? static_cast<double>(curve.size() - 1) / (n - 1) : 0.0);
      absl::StrAppend(&points, absl::StrFormat("%.1f,%.1f", x, kTop + ph * (1 - curve.back())));
    }
    const double last = curve.empty() ? 0 : curve.back();
    absl::StrAppend(
        &out, absl::StrFormat("<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\" "
                              "points=\"%s\"/>\n<text x=\"%d\" y=\"%d\" fill=\"%s\">%d "
                              "opponent%s: %.3f</text>\n",
                              colour, points, kLeft + pw + 10, kTop + 16 + 18 * line, colour, k,
                              k == 1 ? "" : "s", last));
    ++line;
  }
  return out + "</svg>\n";
}

std::vector<std::pair<std::string, std::string>> RunFiles(const Experiment& e,
                                                          const ExperimentRun& run) {
  const Report report = BuildReport(e, run);
  std::vector<std::pair<std::string, std::string>> files = {
      {"merged.mpl", plans::PrintPlan(run.merged)},
      {"report.json", ReportJson(report)},
      {"report.md", ReportMarkdown(report)},
      {"curves.svg", CurvesSvg(report)}};
  for (const auto& [k, plans_by_member] : run.rl_plans) {
    for (size_t m = 0; m < plans_by_member.size(); ++m) {
      files.push_back(
          {absl::StrCat("rl-", e.spec.team(static_cast<int>(m)).role(), "-", k, "opp.mpl"),
           plans::PrintPlan(plans_by_member[m])});
    }
  }
  // §6.1 item 2: each refinement round's plan.
  for (size_t i = 0; i < run.refinements.size(); ++i) {
    files.push_back(
        {absl::StrCat("refined-", i + 1, ".mpl"), plans::PrintPlan(run.refinements[i].merged)});
  }
  return files;
}

}  // namespace mural::experiment
