// The coordinator's Prometheus metrics (docs/monitoring.md lists them all): the counters
// and histograms its hot paths feed (trials accepted, refused, stale; leases; report
// batches; SQLite commits; RPCs), and the values read from the Coordinator at every scrape
// (jobs by state, each running job's progress and success rates, workers).
//
//   metrics::Registry registry;
//   CoordinatorMetrics m(registry);
//   Coordinator c(store, {.metrics = &m});  // the hooks: coordinator.cc, lease_table.cc
//   m.Watch(&c);                            // scrape-time values, until c is gone
//   ... http.Get("/metrics", ...registry.Expose()...)
//
// Thread-safe. Metrics only watch: nothing here changes what a job computes.
#ifndef MURAL_COORDINATOR_METRICS_H_
#define MURAL_COORDINATOR_METRICS_H_

#include <cstddef>
#include <optional>
#include <utility>

#include "absl/status/statusor.h"
#include "base/metrics.h"
#include "coordinator/lease_table.h"
#include "experiment/states.h"

namespace mural::coordinator {

class Coordinator;

class CoordinatorMetrics {
 public:
  // A task's phase and opponent count, when the coordinator still knows the task.
  using TaskKey = std::optional<std::pair<experiment::Phase, int>>;

  explicit CoordinatorMetrics(metrics::Registry& registry);

  // Hooks. Trials of a task whose results were committed and handed to its job.
  void Accepted(experiment::Phase phase, int opponents, size_t trials);
  // A report that ended before its commit, by its outcome: false (a repeat of an accepted
  // report), INVALID_ARGUMENT (refused: not the trials its task asked for), any other
  // error (stale: its claim holds no live lease, its job ended, its worker is unknown).
  void Ended(const TaskKey& key, size_t trials, const absl::StatusOr<bool>& outcome);
  // One group commit of `rows` results.
  void Committed(size_t rows, double seconds);
  // One ReportResults call (or ReportResult: one report) through Coordinator::Report.
  void ReportBatch(size_t reports, double seconds);
  // The lease table's counters (granted, renewed, expired); all null for no metrics.
  static LeaseTable::Options::Counters LeaseCounters(CoordinatorMetrics* m);
  // RPCs by method and code, with their latency (coordinator/rpc_metrics.h feeds it).
  metrics::Family<metrics::Histogram>& rpc_seconds() { return rpc_seconds_; }

  // From now on every scrape reads jobs, progress and workers from `c`, which must outlive
  // the registry's scrapes (stop serving /metrics first). Once.
  void Watch(Coordinator* c);

 private:
  void Collect(Coordinator* c);

  metrics::Family<metrics::Counter>& accepted_;
  metrics::Family<metrics::Counter>& refused_;
  metrics::Family<metrics::Counter>& stale_;
  metrics::Family<metrics::Counter>& repeated_;
  metrics::Counter& leases_granted_;
  metrics::Counter& leases_renewed_;
  metrics::Counter& leases_expired_;
  metrics::Histogram& report_size_;
  metrics::Histogram& report_seconds_;
  metrics::Histogram& commit_seconds_;
  metrics::Histogram& commit_rows_;
  metrics::Family<metrics::Histogram>& rpc_seconds_;
  metrics::Family<metrics::Gauge>& jobs_;
  metrics::Family<metrics::Gauge>& job_trials_;
  metrics::Family<metrics::Gauge>& job_done_;
  metrics::Family<metrics::Gauge>& job_success_;
  metrics::Gauge& workers_registered_;
  metrics::Gauge& workers_active_;
  metrics::Registry& registry_;
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_METRICS_H_
