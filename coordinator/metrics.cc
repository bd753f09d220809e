#include "coordinator/metrics.h"

#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "coordinator/coordinator.h"

namespace mural::coordinator {
namespace {

using metrics::ExponentialBuckets;

constexpr experiment::JobState kJobStates[] = {
    experiment::JobState::JOB_STATE_SUBMITTED, experiment::JobState::JOB_STATE_TRAINING,
    experiment::JobState::JOB_STATE_MERGING,   experiment::JobState::JOB_STATE_APPLICATION,
    experiment::JobState::JOB_STATE_DONE,      experiment::JobState::JOB_STATE_FAILED,
    experiment::JobState::JOB_STATE_CANCELLED};

metrics::Labels KeyLabels(const CoordinatorMetrics::TaskKey& key) {
  if (!key) return {"unknown", "unknown"};
  return {experiment::PhaseName(key->first), absl::StrCat(key->second)};
}

const std::vector<std::string> kTrialLabels = {"phase", "opponents"};
const std::vector<std::string> kJobLabels = {"job", "phase", "opponents"};

}  // namespace

CoordinatorMetrics::CoordinatorMetrics(metrics::Registry& r)
    : accepted_(r.AddCounter("mural_trials_accepted_total",
                             "Trials whose results were committed and handed to their job.",
                             kTrialLabels)),
      refused_(r.AddCounter(
          "mural_trials_refused_total",
          "Trials of reports refused as not the trials their task asked for (the task is "
          "leased again).",
          kTrialLabels)),
      stale_(r.AddCounter("mural_trials_stale_total",
                          "Trials of reports whose claim held no live lease (lapsed, superseded, "
                          "its job ended, an unknown worker); phase unknown once the task is gone.",
                          kTrialLabels)),
      repeated_(r.AddCounter(
          "mural_trials_repeated_total",
          "Trials of repeats of an accepted report (acknowledged, ignored); phase unknown once its "
          "task is forgotten.",
          kTrialLabels)),
      leases_granted_(r.AddCounter("mural_leases_granted_total", "Task leases granted.").With({})),
      leases_renewed_(r.AddCounter("mural_leases_renewed_total", "Lease renewals taken.").With({})),
      leases_expired_(
          r.AddCounter("mural_leases_expired_total", "Leases that lapsed without a result.")
              .With({})),
      report_size_(r.AddHistogram("mural_report_batch_size",
                                  "Reports (tasks) per ReportResults call.", {},
                                  ExponentialBuckets(1, 2, 9))  // 1 .. 256
                       .With({})),
      report_seconds_(r.AddHistogram("mural_report_duration_seconds",
                                     "Time the coordinator took for one ReportResults call "
                                     "(admission, the group commit it waits for, delivery).",
                                     {}, ExponentialBuckets(0.0005, 2, 14))  // 0.5 ms .. 4 s
                          .With({})),
      commit_seconds_(r.AddHistogram("mural_sqlite_commit_duration_seconds",
                                     "Time of one group commit of results to SQLite (one "
                                     "transaction, one fsync).",
                                     {}, ExponentialBuckets(0.0005, 2, 14))
                          .With({})),
      commit_rows_(r.AddHistogram("mural_sqlite_commit_rows",
                                  "Rows written by one group commit (one per task).", {},
                                  ExponentialBuckets(1, 4, 8))  // 1 .. 16384
                       .With({})),
      rpc_seconds_(r.AddHistogram("mural_rpc_duration_seconds",
                                  "gRPC calls served, by full method name and status code, from "
                                  "the call's start to its status (a WatchJob stream: its life).",
                                  {"method", "code"}, ExponentialBuckets(0.0005, 4, 10))),
      jobs_(r.AddGauge("mural_jobs", "Jobs in the store, by state.", {"state"})),
      job_trials_(r.AddGauge("mural_job_trials",
                             "Trials an unfinished job asks for, by phase and opponent count.",
                             kJobLabels)),
      job_done_(r.AddGauge("mural_job_trials_done",
                           "Trials of an unfinished job with results (taken from the store on a "
                           "resume included), by phase and opponent count.",
                           kJobLabels)),
      job_success_(r.AddGauge(
          "mural_job_success_rate",
          "Running success rate of an unfinished job's trials so far (fully successful / done), "
          "by phase and opponent count.",
          kJobLabels)),
      workers_registered_(
          r.AddGauge("mural_workers_registered", "Workers in the registry.").With({})),
      workers_active_(
          r.AddGauge("mural_workers_active", "Workers heard from within two leases.").With({})),
      registry_(r) {}

void CoordinatorMetrics::Accepted(experiment::Phase phase, int opponents, size_t trials) {
  accepted_.With(KeyLabels(std::pair{phase, opponents})).Add(static_cast<double>(trials));
}

void CoordinatorMetrics::Ended(const TaskKey& key, size_t trials,
                               const absl::StatusOr<bool>& outcome) {
  metrics::Family<metrics::Counter>& family =
      outcome.ok()                                                    ? repeated_
      : outcome.status().code() == absl::StatusCode::kInvalidArgument ? refused_
                                                                      : stale_;
  family.With(KeyLabels(key)).Add(static_cast<double>(trials));
}

void CoordinatorMetrics::Committed(size_t rows, double seconds) {
  commit_seconds_.Observe(seconds);
  commit_rows_.Observe(static_cast<double>(rows));
}

void CoordinatorMetrics::ReportBatch(size_t reports, double seconds) {
  report_size_.Observe(static_cast<double>(reports));
  report_seconds_.Observe(seconds);
}

LeaseTable::Options::Counters CoordinatorMetrics::LeaseCounters(CoordinatorMetrics* m) {
  if (!m) return {};
  return {&m->leases_granted_, &m->leases_renewed_, &m->leases_expired_};
}

void CoordinatorMetrics::Watch(Coordinator* c) {
  registry_.OnCollect([this, c] { Collect(c); });
}

void CoordinatorMetrics::Collect(Coordinator* c) {
  std::map<experiment::JobState, int> by_state;
  for (const experiment::JobState s : kJobStates) by_state[s] = 0;
  job_trials_.Clear();
  job_done_.Clear();
  job_success_.Clear();
  if (absl::StatusOr<std::vector<mural::v1::Job>> jobs = c->ListJobs(); jobs.ok()) {
    for (const mural::v1::Job& j : *jobs) {
      ++by_state[j.state()];
      if (experiment::IsTerminal(j.state())) continue;  // bounded: only what still runs
      for (const mural::v1::Job::CountProgress& p : j.counts()) {
        const metrics::Labels labels = {absl::StrCat(j.id()), experiment::PhaseName(p.phase()),
                                        absl::StrCat(p.opponents())};
        job_trials_.With(labels).Set(p.total());
        job_done_.With(labels).Set(p.done());
        if (p.done() > 0)
          job_success_.With(labels).Set(static_cast<double>(p.successes()) / p.done());
      }
    }
  }
  jobs_.Clear();
  for (const auto& [state, n] : by_state) jobs_.With({experiment::JobStateName(state)}).Set(n);
  const std::vector<mural::v1::WorkerInfo> workers = c->Workers();
  int active = 0;
  for (const mural::v1::WorkerInfo& w : workers) active += w.active() ? 1 : 0;
  workers_registered_.Set(static_cast<double>(workers.size()));
  workers_active_.Set(active);
}

}  // namespace mural::coordinator
