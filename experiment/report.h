// The report of an experiment run, laid out beside Chapter 5: cases per step and role
// (Tables 5.2-5.5), success rates per mode and opponent count (Tables 5.6/5.10/5.14/5.18)
// with the dissertation's numbers, the mean and standard deviation of RL's last 100
// running success rates (Table 5.7 and peers), paired t-tests overall (the five per-count
// rates, Table 5.8) and per opponent count (trial by trial, Table 5.9), and the running RL
// success curves (Figs. 5.1-5.4). Three renderings: JSON, Markdown, SVG.
//
//   Report r = BuildReport(experiment, run);
//   WriteFile("report.json", ReportJson(r));
#ifndef MURAL_EXPERIMENT_REPORT_H_
#define MURAL_EXPERIMENT_REPORT_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "experiment/dissertation.h"
#include "experiment/driver.h"
#include "experiment/statistics.h"

namespace mural::experiment {

struct Report {
  std::string plan;
  std::string spec;
  std::vector<int> opponents;
  std::map<std::string, int> trials;                          // phase -> trials run
  std::map<std::string, std::map<int, double>> success_rate;  // mode -> count -> rate
  std::map<int, double> rl_last100_mean, rl_last100_std;      // count -> value
  struct Cases {
    int step = 0;      // the plan's number
    int position = 0;  // from 1, as Chapter 5 counts steps
    std::string role;
    int count = 0;
  };
  std::vector<Cases> cases;
  double generalize_grid = 0;  // the spec's (§6.1 item 3); 0: the plain merge
  struct Test {
    std::string comparison;  // "RL vs Retrieval", "RL vs Search", "Retrieval vs Search"
    std::string opponents;   // "all" (the per-count rates paired) or "1".."5" (trials paired)
    TTest test;
  };
  std::vector<Test> t_tests;
  std::map<int, std::vector<double>> rl_curves;  // count -> running success rate per trial
  // Phase -> count -> reason (ReasonKey; "unknown" for results from before reasons were
  // kept) -> failed roles: each failed team agent of each trial counts once.
  std::map<std::string, std::map<int, std::map<std::string, int>>> failures;
  std::optional<DissertationResults> dissertation;
  // §6.1 item 2: row 0 the pipeline (its merged plan, retrieval and RL), then one row per
  // refinement round; empty when the spec has no refine_rounds.
  struct Round {
    int round = 0;
    int retrained = 0;   // the round before's failed retrieval scenarios trained on
    int successful = 0;  // of them, fully successful (their cases were merged)
    int cases = 0;       // in the round's merged plan
    std::map<int, double> retrieval, rl;  // count -> rate (RL: mean of the last 100)
  };
  std::vector<Round> refinement;
};

// RL's rate is the mean of the last 100 values of its running success rate (§5.3: "the
// average of the last 100"); retrieval's and search's are successes over trials.
Report BuildReport(const Experiment& e, const ExperimentRun& run);

std::string ReportJson(const Report& r);
std::string ReportMarkdown(const Report& r);
std::string CurvesSvg(const Report& r);

// Everything a run writes, as (file name, bytes): merged.mpl, report.json, report.md,
// curves.svg and rl-<role>-<k>opp.mpl — the same list for `mural run` and the coordinator.
std::vector<std::pair<std::string, std::string>> RunFiles(const Experiment& e,
                                                          const ExperimentRun& run);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_REPORT_H_
