#include "cli/local_job.h"

#include <utility>

#include "experiment/states.h"

namespace mural::cli {

using experiment::JobState;
using experiment::Phase;

LocalJob::LocalJob(const experiment::Experiment& e, Clock* clock, ChangeFn on_change)
    : clock_(clock),
      on_change_(std::move(on_change)),
      start_(clock->Now()),
      per_count_(experiment::CountsOf(e.spec)) {
  const experiment::TrialCounts& per_count = per_count_;
  absl::MutexLock lock(&mu_);
  job_.set_refine_rounds(e.spec.refine_rounds());
  job_.set_name(e.spec.name());
  job_.set_plan(e.plan.name);
  job_.set_scale(e.scale);
  job_.set_state(JobState::JOB_STATE_TRAINING);
  for (const auto& member : e.spec.team()) job_.add_roles(member.role());
  for (int k : e.spec.opponent_counts()) job_.add_opponent_counts(k);
  // In the coordinator's order (experiment::kPhases, then the spec's opponent counts), with
  // RunExperiment's totals.
  for (const Phase phase : experiment::kPhases) {
    const int n = phase == Phase::PHASE_TRAIN ? per_count.training
                  : phase == Phase::PHASE_RL  ? per_count.rl
                                              : per_count.test;
    phase_index_[phase] = job_.progress_size();
    mural::v1::Job::PhaseProgress* p = job_.add_progress();
    p->set_phase(phase);
    p->set_total(n * e.spec.opponent_counts_size());
    for (int k : e.spec.opponent_counts()) {
      count_index_[{phase, k}] = job_.counts_size();
      mural::v1::Job::CountProgress* c = job_.add_counts();
      c->set_phase(phase);
      c->set_opponents(k);
      c->set_total(n);
    }
  }
  ChangedLocked();
}

void LocalJob::TrialDone(const experiment::TrialRequest& request,
                         const experiment::TrialResult& result) {
  absl::MutexLock lock(&mu_);
  if (request.round == job_.refine_round() && request.round > 0 &&
      request.phase != Phase::PHASE_TRAIN && job_.state() != JobState::JOB_STATE_APPLICATION) {
    job_.set_state(JobState::JOB_STATE_APPLICATION);  // the round's merge is done
  }
  auto p = phase_index_.find(request.phase);
  auto c = count_index_.find({request.phase, request.opponents});
  if (p == phase_index_.end() || c == count_index_.end()) return;  // not a trial of the spec
  mural::v1::Job::PhaseProgress& phase = *job_.mutable_progress(p->second);
  phase.set_done(phase.done() + 1);
  mural::v1::Job::CountProgress& count = *job_.mutable_counts(c->second);
  count.set_done(count.done() + 1);
  if (result.success) count.set_successes(count.successes() + 1);
  if (request.phase == Phase::PHASE_TRAIN && phase.done() == phase.total() &&
      job_.state() == JobState::JOB_STATE_TRAINING) {
    job_.set_state(JobState::JOB_STATE_MERGING);
  }
  ChangedLocked();
}

void LocalJob::RoundStarted(int round, const std::map<int, int>& retrained) {
  absl::MutexLock lock(&mu_);
  job_.set_refine_round(round);
  job_.set_state(JobState::JOB_STATE_TRAINING);
  for (auto& [phase, index] : phase_index_) {
    if (phase == Phase::PHASE_SEARCH) continue;  // rounds do not search
    mural::v1::Job::PhaseProgress& p = *job_.mutable_progress(index);
    p.set_done(0);
    p.set_total(0);
  }
  for (auto& [key, index] : count_index_) {
    const auto [phase, k] = key;
    if (phase == Phase::PHASE_SEARCH) continue;
    auto trained = retrained.find(k);
    const int n = phase == Phase::PHASE_TRAIN ? (trained == retrained.end() ? 0 : trained->second)
                  : phase == Phase::PHASE_RL  ? per_count_.rl
                                              : per_count_.test;
    mural::v1::Job::CountProgress& c = *job_.mutable_counts(index);
    c.set_done(0);
    c.set_successes(0);
    c.clear_curve();
    c.set_total(n);
    mural::v1::Job::PhaseProgress& p = *job_.mutable_progress(phase_index_.at(phase));
    p.set_total(p.total() + n);
  }
  ChangedLocked();
}

void LocalJob::Merged() {
  absl::MutexLock lock(&mu_);
  job_.set_state(JobState::JOB_STATE_APPLICATION);
  ChangedLocked();
}

void LocalJob::End(const absl::Status& status) {
  absl::MutexLock lock(&mu_);
  if (status.ok()) {
    job_.set_state(JobState::JOB_STATE_DONE);
  } else {
    job_.set_state(JobState::JOB_STATE_FAILED);
    job_.set_reason(std::string(status.message()));
  }
  ChangedLocked();
}

mural::v1::Job LocalJob::job() const {
  absl::MutexLock lock(&mu_);
  return job_;
}

void LocalJob::ChangedLocked() {
  int64_t done = 0, total = 0;
  for (const mural::v1::Job::PhaseProgress& p : job_.progress()) {
    done += p.done();
    total += p.total();
  }
  // As the coordinator reckons them: trials done since the start, the rest at that pace.
  const double secs = absl::ToDoubleSeconds(clock_->Now() - start_);
  job_.set_trials_per_second(secs > 0 ? done / secs : 0);
  job_.set_eta_seconds(!experiment::IsTerminal(job_.state()) && job_.trials_per_second() > 0
                           ? (total - done) / job_.trials_per_second()
                           : 0);
  if (on_change_) on_change_(job_);
}

}  // namespace mural::cli
