// A small Prometheus registry: counters, gauges and histograms, each a family of children
// told apart by label values, written out in the text exposition format 0.0.4
// (https://prometheus.io/docs/instrumenting/exposition_formats/). Debian has no C++
// Prometheus client; this is the part of one the daemons need, and nothing that talks to a
// network (the HTTP server is base/http_server.h).
//
//   metrics::Registry r;
//   metrics::Family<metrics::Counter>& trials =
//       r.AddCounter("mural_trials_accepted_total", "Trials accepted.", {"phase", "opponents"});
//   trials.With({"train", "3"}).Add(8);
//   metrics::Histogram& commit = r.AddHistogram("mural_commit_seconds", "...", {},
//                                               metrics::ExponentialBuckets(0.001, 2,
//                                               12)).With({});
//   commit.Observe(0.004);
//   r.OnCollect([&] { jobs.With({"done"}).Set(CountDone()); });  // values read at scrape time
//   std::string text = r.Expose();  // served as kContentType
//
// Names and label names are the program's own constants: a malformed or repeated one is a
// programming error (assert), not a Status. Label values are anything; they are escaped.
// Everything is thread-safe: counters and gauges are atomics, a histogram takes its own
// mutex, a family's map of children its own. A child's reference stays valid for the
// registry's life unless its family is Clear()ed (only collect hooks do that, for families
// they rebuild at every scrape). Metrics never feed back into what a program computes.
#ifndef MURAL_BASE_METRICS_H_
#define MURAL_BASE_METRICS_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"

namespace mural::metrics {

// The Content-Type of Registry::Expose's text.
inline constexpr absl::string_view kContentType = "text/plain; version=0.0.4; charset=utf-8";

// Label values, in the order of their family's label names.
using Labels = std::vector<std::string>;

class Counter {
 public:
  // v >= 0: a counter only grows (Prometheus reads a drop as a restart).
  void Add(double v = 1);
  // For a counter kept elsewhere (a client's own count, read at scrape time), which must
  // only grow too.
  void Set(double v) { value_.store(v, std::memory_order_relaxed); }
  double value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0};
};

class Gauge {
 public:
  void Set(double v) { value_.store(v, std::memory_order_relaxed); }
  void Add(double v) { value_.fetch_add(v, std::memory_order_relaxed); }
  double value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0};
};

class Histogram {
 public:
  // `bounds`: the buckets' upper bounds, increasing; +Inf is added.
  explicit Histogram(std::vector<double> bounds);
  void Observe(double v);
  struct Snapshot {
    std::vector<double> bounds;     // without +Inf
    std::vector<uint64_t> buckets;  // cumulative: observations <= bounds[i]; then +Inf
    double sum = 0;
    uint64_t count = 0;
  };
  Snapshot snapshot() const;

 private:
  const std::vector<double> bounds_;
  mutable absl::Mutex mu_;
  std::vector<uint64_t> counts_ ABSL_GUARDED_BY(mu_);  // per bucket, +Inf last
  double sum_ ABSL_GUARDED_BY(mu_) = 0;
};

// `count` bounds: start, start*factor, ... (start > 0, factor > 1).
std::vector<double> ExponentialBuckets(double start, double factor, int count);

// Seconds since construction on the monotonic clock: for latencies.
class Stopwatch {
 public:
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

class FamilyBase {
 public:
  FamilyBase(std::string name, std::string help, std::string type,
             std::vector<std::string> label_names);
  virtual ~FamilyBase() = default;
  // Appends this family's lines (HELP, TYPE, one line per child or bucket) to `out`.
  virtual void Write(std::string& out) const = 0;
  const std::string& name() const { return name_; }

 protected:
  // `name{a="x",b="y"<extra>} value\n`; `extra` is a further label, already formatted.
  void WriteSample(std::string& out, absl::string_view suffix, const Labels& values,
                   absl::string_view extra, double value) const;
  const std::string name_, help_, type_;
  const std::vector<std::string> label_names_;
};

template <typename T>
class Family final : public FamilyBase {
 public:
  Family(std::string name, std::string help, std::string type, std::vector<std::string> label_names,
         std::function<std::unique_ptr<T>()> make)
      : FamilyBase(std::move(name), std::move(help), std::move(type), std::move(label_names)),
        make_(std::move(make)) {
    if (label_names_.empty()) With({});  // an unlabelled metric is exposed from the start
  }
  // The child with these label values (as many as the family has names), made at first use.
  T& With(const Labels& values) ABSL_LOCKS_EXCLUDED(mu_);
  // Drops every child: for a collect hook that sets this family's children afresh.
  void Clear() ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    children_.clear();
  }
  void Write(std::string& out) const override ABSL_LOCKS_EXCLUDED(mu_);

 private:
  const std::function<std::unique_ptr<T>()> make_;
  mutable absl::Mutex mu_;
  std::map<Labels, std::unique_ptr<T>> children_ ABSL_GUARDED_BY(mu_);
};

class Registry {
 public:
  // A name is [a-zA-Z_:][a-zA-Z0-9_:]*, unique in the registry; a label name
  // [a-zA-Z_][a-zA-Z0-9_]*, not "le" for a histogram. Counters end in _total (conventions).
  Family<Counter>& AddCounter(std::string name, std::string help,
                              std::vector<std::string> label_names = {});
  Family<Gauge>& AddGauge(std::string name, std::string help,
                          std::vector<std::string> label_names = {});
  Family<Histogram>& AddHistogram(std::string name, std::string help,
                                  std::vector<std::string> label_names, std::vector<double> bounds);
  // Run at the start of every Expose, in the order added, one scrape at a time: hooks set
  // values read from elsewhere (a coordinator's jobs, /proc) just before they are written.
  void OnCollect(std::function<void()> hook) ABSL_LOCKS_EXCLUDED(mu_);
  // Every family, in the order added, children sorted by label values.
  std::string Expose() ABSL_LOCKS_EXCLUDED(collect_mu_, mu_);

 private:
  template <typename T>
  Family<T>& Add(std::unique_ptr<Family<T>> f) ABSL_LOCKS_EXCLUDED(mu_);

  absl::Mutex collect_mu_ ABSL_ACQUIRED_BEFORE(mu_);  // one Expose at a time
  absl::Mutex mu_;
  std::vector<std::unique_ptr<FamilyBase>> families_ ABSL_GUARDED_BY(mu_);
  std::vector<std::function<void()>> hooks_ ABSL_GUARDED_BY(mu_);
};

// The standard process metrics of Prometheus' client libraries, read from /proc/self at
// every scrape: process_cpu_seconds_total, process_resident_memory_bytes,
// process_virtual_memory_bytes, process_start_time_seconds, process_open_fds,
// process_threads. (Their names have no mural_ prefix: dashboards and alerts everywhere
// expect these.)
void AddProcessMetrics(Registry& r);

// The exposition format's spelling of a sample value or an le bound: integers without a
// point, +Inf, -Inf, NaN, else the shortest decimal that reads back as the same double.
std::string FormatValue(double v);

}  // namespace mural::metrics

#endif  // MURAL_BASE_METRICS_H_
