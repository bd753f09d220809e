#include "experiment/driver.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "base/status_macros.h"
#include "plans/merge.h"

namespace mural::experiment {

Scenario ScenarioOf(const mural::v1::ExperimentSpec& spec, const TrialRequest& q) {
  if (q.phase == Phase::PHASE_TRAIN) {
    return q.round == 0 ? MakeScenario(spec, ScenarioSet::kTraining, q.opponents, q.index)
                        : MakeScenario(spec, ScenarioSet::kTest, q.opponents, q.index, q.round - 1);
  }
  return MakeScenario(spec, ScenarioSet::kTest, q.opponents, q.index, q.round);
}

TrialCounts CountsOf(const mural::v1::ExperimentSpec& spec) {
  return {std::max(1, spec.training_trials()), std::max(1, spec.test_trials()),
          std::max(1, spec.rl_trials())};
}

absl::StatusOr<ChainRun> RunChainRounds(const ChainSegment& segment, const RoundRunner& run_round) {
  ChainRun out;
  std::vector<plans::Plan>& state = out.plans;
  for (const plans::Plan* p : segment.plans) state.push_back(*p);
  std::vector<const plans::Plan*> now;
  for (const plans::Plan& p : state) now.push_back(&p);
  const int round = std::max(1, segment.round_size);
  for (int start = segment.first; start < segment.end; start += round) {
    std::vector<TrialRequest> requests;
    for (int i = start; i < std::min(segment.end, start + round); ++i) {
      requests.push_back({Phase::PHASE_RL, segment.opponents, i, now, segment.refine_round});
    }
    MURAL_ASSIGN_OR_RETURN(std::vector<TrialResult> results,
                           run_round(requests, static_cast<size_t>(start - segment.first)));
    for (TrialResult& result : results) {  // in trial order
      for (size_t m = 0; m < result.agents.size() && m < state.size(); ++m) {
        ApplyReinforcement(result.agents[m], &state[m]);
      }
      out.results.push_back(std::move(result));
    }
  }
  return out;
}

absl::StatusOr<ChainRun> Executor::RunChain(const ChainSegment& segment,
                                            const std::function<void(size_t)>& done) {
  return RunChainRounds(segment, [&](const std::vector<TrialRequest>& round, size_t offset) {
    return Run(round, [&](size_t i) {
      if (done) done(offset + i);
    });
  });
}

namespace {

// Runs batches, reporting each finished trial to the phase it belongs to. Batches may run
// at once from several threads (the RL chains, retrieval and search); progress is
// serialized here.
class Batch {
 public:
  Batch(Executor& executor, const ProgressFn& progress, const std::map<Phase, int>& total)
      : executor_(executor), progress_(progress), total_(total) {}

  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests) {
    return executor_.Run(requests, [&](size_t i) { Done(requests[i].phase); });
  }
  absl::StatusOr<ChainRun> RunChain(const ChainSegment& segment) {
    return executor_.RunChain(segment, [&](size_t) { Done(Phase::PHASE_RL); });
  }
  size_t Parallelism() const { return executor_.Parallelism(); }

 private:
  Executor& executor_;
  const ProgressFn& progress_;
  const std::map<Phase, int>& total_;
  void Done(Phase p) {
    absl::MutexLock lock(&mu_);
    const int d = ++done_[p];
    if (progress_) progress_(p, d, total_.at(p));
  }

  absl::Mutex mu_;
  std::map<Phase, int> done_ ABSL_GUARDED_BY(mu_);
};

// Trials asked of the executor at once: chunks of kChunk requests, at most kWindow chunks
// in flight. However many trials a phase has, the driver and its executor hold requests
// (and a coordinator tasks) for no more than kChunk * kWindow of them; overlapping chunks
// keep the executor busy while the oldest chunk's last trials finish. An executor that
// runs more than half that many at once (a large cluster) gets chunks of a quarter of
// twice its parallelism: the window follows the cluster, never the job's size.
constexpr size_t kChunk = 4096;
constexpr size_t kWindow = 4;
size_t ChunkFor(const Batch& batch) {
  return std::max(kChunk, (2 * batch.Parallelism() + kWindow - 1) / kWindow);
}

// Runs requests 0..n-1, made by `make(i)` when their chunk starts; `take(i, result)` gets
// every result in request order. The first error in request order stops it (after the
// chunks in flight have returned).
absl::Status RunWindowed(Batch& batch, size_t n, const std::function<TrialRequest(size_t)>& make,
                         const std::function<void(size_t, TrialResult&&)>& take) {
  struct Chunk {
    size_t first = 0;
    std::vector<TrialRequest> requests;
    absl::StatusOr<std::vector<TrialResult>> results;
    std::thread thread;
  };
  std::deque<std::unique_ptr<Chunk>> running;
  size_t next = 0;
  auto start = [&] {
    auto c = std::make_unique<Chunk>();
    c->first = next;
    const size_t chunk = ChunkFor(batch);
    for (; next < n && c->requests.size() < chunk; ++next) c->requests.push_back(make(next));
    Chunk* raw = c.get();
    raw->thread = std::thread([&batch, raw] { raw->results = batch.Run(raw->requests); });
    running.push_back(std::move(c));
  };
  absl::Status status;
  while (next < n && running.size() < kWindow) start();
  while (!running.empty()) {
    Chunk& c = *running.front();
    c.thread.join();
    if (!c.results.ok() && status.ok()) status = c.results.status();
    if (status.ok()) {
      for (size_t j = 0; j < c.results->size(); ++j) take(c.first + j, std::move((*c.results)[j]));
    }
    running.pop_front();
    while (status.ok() && next < n && running.size() < kWindow) start();
  }
  return status;
}

// What the phases of RunExperiment share: the experiment, its batches, the opponent counts
// and, for each team member, the skeletal plan.
struct Phases {
  const Experiment& e;
  Batch& batch;
  std::vector<int> ks;
  std::vector<const plans::Plan*> skeletal;
};

// Training, then the merge of every fully successful trial in (count, index) order into
// run->merged.
absl::Status TrainAndMerge(const Phases& ph, ExperimentRun* run) {
  const std::vector<int>& ks = ph.ks;
  const size_t per_count = static_cast<size_t>(run->counts.training);
  std::vector<plans::Plan> contributions = {ph.e.plan};
  absl::Status trained = RunWindowed(
      ph.batch, per_count * ks.size(),
      [&](size_t r) {
        return TrialRequest{Phase::PHASE_TRAIN, ks[r / per_count], static_cast<int>(r % per_count),
                            ph.skeletal};
      },
      [&](size_t r, TrialResult&& result) {
        if (result.success) {
          contributions.push_back(PlanWithCases(ph.e.plan, RetainedCases(result)));
        }
        run->results[Phase::PHASE_TRAIN][ks[r / per_count]].push_back(std::move(result));
      });
  if (!trained.ok()) return trained;
  MURAL_ASSIGN_OR_RETURN(run->merged,
                         plans::MergeOwnedPlans(std::move(contributions), {},
                                                {.generalize_grid = ph.e.spec.generalize_grid()}));
  return absl::OkStatus();
}

// Retrieval and search, per count and index: retrieval (with the merged plan), then search.
// Writes only its own slots of `run`, made beforehand.
absl::Status RunTests(const Phases& ph, ExperimentRun* run) {
  const std::vector<const plans::Plan*> merged_plan(ph.skeletal.size(), &run->merged);
  const size_t per_count = 2 * static_cast<size_t>(run->counts.test);
  auto request = [&](size_t r) {
    const size_t i = r % per_count;
    return i % 2 == 0 ? TrialRequest{Phase::PHASE_RETRIEVAL, ph.ks[r / per_count],
                                     static_cast<int>(i / 2), merged_plan}
                      : TrialRequest{Phase::PHASE_SEARCH, ph.ks[r / per_count],
                                     static_cast<int>(i / 2), ph.skeletal};
  };
  return RunWindowed(ph.batch, per_count * ph.ks.size(), request,
                     [&](size_t r, TrialResult&& result) {
                       // at(): lookups only, safe across threads
                       const TrialRequest q = request(r);
                       run->results.at(q.phase).at(q.opponents).push_back(std::move(result));
                     });
}

// Opponent count k's RL chain from `plan` (every member's start) on round `round`'s test set,
// into `plans_out` and `results_out` (k's slots, made beforehand).
absl::Status RunRlChain(const Phases& ph, int k, const plans::Plan& plan, int round,
                        std::vector<plans::Plan>* plans_out,
                        std::vector<TrialResult>* results_out) {
  const std::vector<const plans::Plan*> start(ph.skeletal.size(), &plan);
  MURAL_ASSIGN_OR_RETURN(ChainRun chain,
                         ph.batch.RunChain({k, 0, CountsOf(ph.e.spec).rl,
                                            std::max(1, ph.e.spec.rl_round_size()), start, round}));
  *plans_out = std::move(chain.plans);
  *results_out = std::move(chain.results);
  return absl::OkStatus();
}

// Runs `tests` and every count's `chain` at once, a thread each, so the chains' round trips
// leave no executor idle. The first error: the tests', else the chains' in count order.
absl::Status TestsBesideChains(const std::vector<int>& ks,
                               const std::function<absl::Status()>& tests,
                               const std::function<absl::Status(int)>& chain) {
  absl::Status tests_status;
  std::thread tests_thread([&] { tests_status = tests(); });
  std::vector<absl::Status> chain_status(ks.size());
  std::vector<std::thread> chains;
  for (size_t c = 0; c < ks.size(); ++c) {
    chains.emplace_back([&, c] { chain_status[c] = chain(ks[c]); });
  }
  tests_thread.join();
  for (std::thread& t : chains) t.join();
  if (!tests_status.ok()) return tests_status;
  for (const absl::Status& s : chain_status) {
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

// Application. Retrieval and search, and each opponent count's RL chain, are independent:
// they run at once, so the chains' round trips leave no executor idle. Each writes only
// its own slots of `run`, made before the threads start. The first error: the tests', else
// the chains' in count order.
absl::Status Apply(const Phases& ph, ExperimentRun* run) {
  for (int k : ph.ks) {
    run->rl_plans[k];  // filled by the count's chain
    for (Phase p : {Phase::PHASE_RETRIEVAL, Phase::PHASE_SEARCH, Phase::PHASE_RL})
      run->results[p][k];
  }
  return TestsBesideChains(
      ph.ks, [&] { return RunTests(ph, run); },
      [&](int k) {
        return RunRlChain(ph, k, run->merged, 0, &run->rl_plans.at(k),
                          &run->results.at(Phase::PHASE_RL).at(k));
      });
}

// The (opponent count, index) of every failed trial, in count and index order.
std::vector<std::pair<int, int>> FailedScenarios(
    const std::map<int, std::vector<TrialResult>>& results) {
  std::vector<std::pair<int, int>> failed;
  for (const auto& [k, got] : results) {
    for (size_t i = 0; i < got.size(); ++i) {
      if (!got[i].success) failed.emplace_back(k, static_cast<int>(i));
    }
  }
  return failed;
}

// §6.1 item 2, refinement round r: train on the scenarios of the round before's test set
// where retrieval failed (training's mode, seeded by the scenario as every trial is), merge
// what the fully successful ones retained into the round before's plan, then retrieval and
// each count's RL chain on test set r, at once as in Apply.
absl::Status Refine(const Phases& ph, int r, const TrialCounts& counts, const plans::Plan& before,
                    const std::vector<std::pair<int, int>>& failed,
                    ExperimentRun::Refinement* out) {
  for (int k : ph.ks) {
    out->retrained[k];
    out->rl_plans[k];
    for (Phase p : {Phase::PHASE_TRAIN, Phase::PHASE_RETRIEVAL, Phase::PHASE_RL})
      out->results[p][k];
  }
  for (const auto& [k, i] : failed) out->retrained.at(k).push_back(i);
  std::vector<plans::Plan> contributions = {before};
  MURAL_RETURN_IF_ERROR(RunWindowed(
      ph.batch, failed.size(),
      [&](size_t j) {
        return TrialRequest{Phase::PHASE_TRAIN, failed[j].first, failed[j].second, ph.skeletal, r};
      },
      [&](size_t j, TrialResult&& result) {
        if (result.success) {
          contributions.push_back(PlanWithCases(ph.e.plan, RetainedCases(result)));
        }
        out->results.at(Phase::PHASE_TRAIN).at(failed[j].first).push_back(std::move(result));
      }));
  MURAL_ASSIGN_OR_RETURN(out->merged,
                         plans::MergeOwnedPlans(std::move(contributions), {},
                                                {.generalize_grid = ph.e.spec.generalize_grid()}));
  const std::vector<const plans::Plan*> plan(ph.skeletal.size(), &out->merged);
  const size_t test = static_cast<size_t>(counts.test);
  return TestsBesideChains(
      ph.ks,
      [&] {
        return RunWindowed(
            ph.batch, test * ph.ks.size(),
            [&](size_t i) {
              return TrialRequest{Phase::PHASE_RETRIEVAL, ph.ks[i / test],
                                  static_cast<int>(i % test), plan, r};
            },
            [&](size_t i, TrialResult&& result) {
              out->results.at(Phase::PHASE_RETRIEVAL)
                  .at(ph.ks[i / test])
                  .push_back(std::move(result));
            });
      },
      [&](int k) {
        return RunRlChain(ph, k, out->merged, r, &out->rl_plans.at(k),
                          &out->results.at(Phase::PHASE_RL).at(k));
      });
}

}  // namespace

absl::StatusOr<ExperimentRun> RunExperiment(const Experiment& e, Executor& executor,
                                            const ProgressFn& progress, const MergedFn& on_merged,
                                            const RoundFn& on_round) {
  if (e.scale == 0) {
    return absl::FailedPreconditionError("the experiment is not scaled (experiment::Scaled)");
  }
  ExperimentRun run;
  run.counts = CountsOf(e.spec);
  const std::vector<int> ks(e.spec.opponent_counts().begin(), e.spec.opponent_counts().end());
  const int nk = static_cast<int>(ks.size());
  const std::map<Phase, int> total = {{Phase::PHASE_TRAIN, run.counts.training * nk},
                                      {Phase::PHASE_RETRIEVAL, run.counts.test * nk},
                                      {Phase::PHASE_SEARCH, run.counts.test * nk},
                                      {Phase::PHASE_RL, run.counts.rl * nk}};
  Batch batch(executor, progress, total);
  const size_t members = e.spec.team_size();
  const Phases ph{e, batch, ks, std::vector<const plans::Plan*>(members, &e.plan)};
  MURAL_RETURN_IF_ERROR(TrainAndMerge(ph, &run));
  if (on_merged) on_merged(run.merged);
  MURAL_RETURN_IF_ERROR(Apply(ph, &run));
  for (int r = 1; r <= e.spec.refine_rounds(); ++r) {
    const bool first = run.refinements.empty();
    const plans::Plan& before = first ? run.merged : run.refinements.back().merged;
    const std::vector<std::pair<int, int>> failed = FailedScenarios(
        (first ? run.results : run.refinements.back().results).at(Phase::PHASE_RETRIEVAL));
    if (on_round) {
      std::map<int, int> retrained;
      for (int k : ks) retrained[k];
      for (const auto& [k, i] : failed) ++retrained[k];
      on_round(r, retrained);
    }
    const std::map<Phase, int> round_total = {{Phase::PHASE_TRAIN, static_cast<int>(failed.size())},
                                              {Phase::PHASE_RETRIEVAL, run.counts.test * nk},
                                              {Phase::PHASE_RL, run.counts.rl * nk}};
    Batch round_batch(executor, progress, round_total);
    const Phases round{e, round_batch, ks, ph.skeletal};
    ExperimentRun::Refinement next;
    MURAL_RETURN_IF_ERROR(Refine(round, r, run.counts, before, failed, &next));
    run.refinements.push_back(std::move(next));
  }
  return run;
}

}  // namespace mural::experiment
