#include "base/metrics.h"

#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/read_file.h"

namespace mural::metrics {
namespace {

[[maybe_unused]] bool ValidName(absl::string_view name, bool colons) {
  if (name.empty()) return false;
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool ok = absl::ascii_isalpha(c) || c == '_' || (colons && c == ':') ||
                    (i > 0 && absl::ascii_isdigit(c));
    if (!ok) return false;
  }
  return true;
}

// HELP text: backslash and newline escaped; a label value: the double quote too.
void AppendEscaped(std::string& out, absl::string_view s, bool quote) {
  for (const char c : s) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (quote && c == '"') {
      out += "\\\"";
    } else {
      out += c;
    }
  }
}

}  // namespace

std::string FormatValue(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  if (v == std::floor(v) && std::fabs(v) < 1e15) return absl::StrCat(static_cast<int64_t>(v));
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void Counter::Add(double v) {
  assert(v >= 0);
  value_.fetch_add(v, std::memory_order_relaxed);
}

Histogram::Histogram(std::vector<double> bounds)
    : bounds_(std::move(bounds)), counts_(bounds_.size() + 1, 0) {
  assert(std::is_sorted(bounds_.begin(), bounds_.end()));
}

void Histogram::Observe(double v) {
  // The first bucket whose bound is >= v (le is "less than or equal").
  const size_t i = std::lower_bound(bounds_.begin(), bounds_.end(), v) - bounds_.begin();
  absl::MutexLock lock(&mu_);
  ++counts_[i];
  sum_ += v;
}

Histogram::Snapshot Histogram::snapshot() const {
  Snapshot s;
  s.bounds = bounds_;
  absl::MutexLock lock(&mu_);
  uint64_t running = 0;
  for (const uint64_t c : counts_) {
    running += c;
    s.buckets.push_back(running);
  }
  s.sum = sum_;
  s.count = running;
  return s;
}

std::vector<double> ExponentialBuckets(double start, double factor, int count) {
  assert(start > 0 && factor > 1 && count > 0);
  std::vector<double> out;
  for (double b = start; static_cast<int>(out.size()) < count; b *= factor) out.push_back(b);
  return out;
}

FamilyBase::FamilyBase(std::string name, std::string help, std::string type,
                       std::vector<std::string> label_names)
    : name_(std::move(name)),
      help_(std::move(help)),
      type_(std::move(type)),
      label_names_(std::move(label_names)) {
  assert(ValidName(name_, /*colons=*/true));
  for (const std::string& l : label_names_) {
    assert(ValidName(l, /*colons=*/false) && !absl::StartsWith(l, "__"));
    assert(type_ != "histogram" || l != "le");
    (void)l;
  }
}

void FamilyBase::WriteSample(std::string& out, absl::string_view suffix, const Labels& values,
                             absl::string_view extra, double value) const {
  absl::StrAppend(&out, name_, suffix);
  if (!values.empty() || !extra.empty()) {
    out += '{';
    for (size_t i = 0; i < values.size(); ++i) {
      if (i > 0) out += ',';
      absl::StrAppend(&out, label_names_[i], "=\"");
      AppendEscaped(out, values[i], /*quote=*/true);
      out += '"';
    }
    if (!extra.empty()) absl::StrAppend(&out, values.empty() ? "" : ",", extra);
    out += '}';
  }
  absl::StrAppend(&out, " ", FormatValue(value), "\n");
}

template <typename T>
T& Family<T>::With(const Labels& values) {
  assert(values.size() == label_names_.size());
  absl::MutexLock lock(&mu_);
  std::unique_ptr<T>& child = children_[values];
  if (!child) child = make_();
  return *child;
}

namespace {

void WriteHeader(std::string& out, const std::string& name, const std::string& help,
                 const std::string& type) {
  absl::StrAppend(&out, "# HELP ", name, " ");
  AppendEscaped(out, help, /*quote=*/false);
  absl::StrAppend(&out, "\n# TYPE ", name, " ", type, "\n");
}

}  // namespace

template <>
void Family<Counter>::Write(std::string& out) const {
  WriteHeader(out, name_, help_, type_);
  absl::MutexLock lock(&mu_);
  for (const auto& [values, c] : children_) WriteSample(out, "", values, "", c->value());
}

template <>
void Family<Gauge>::Write(std::string& out) const {
  WriteHeader(out, name_, help_, type_);
  absl::MutexLock lock(&mu_);
  for (const auto& [values, g] : children_) WriteSample(out, "", values, "", g->value());
}

template <>
void Family<Histogram>::Write(std::string& out) const {
  WriteHeader(out, name_, help_, type_);
  absl::MutexLock lock(&mu_);
  for (const auto& [values, h] : children_) {
    const Histogram::Snapshot s = h->snapshot();
    for (size_t i = 0; i < s.buckets.size(); ++i) {
      const std::string le = i < s.bounds.size() ? FormatValue(s.bounds[i]) : "+Inf";
      WriteSample(out, "_bucket", values, absl::StrCat("le=\"", le, "\""),
                  static_cast<double>(s.buckets[i]));
    }
    WriteSample(out, "_sum", values, "", s.sum);
    WriteSample(out, "_count", values, "", static_cast<double>(s.count));
  }
}

template class Family<Counter>;
template class Family<Gauge>;
template class Family<Histogram>;

template <typename T>
Family<T>& Registry::Add(std::unique_ptr<Family<T>> f) {
  absl::MutexLock lock(&mu_);
  for (const auto& other : families_) {
    assert(other->name() != f->name());
    (void)other;
  }
  Family<T>& out = *f;
  families_.push_back(std::move(f));
  return out;
}

Family<Counter>& Registry::AddCounter(std::string name, std::string help,
                                      std::vector<std::string> label_names) {
  return Add(std::make_unique<Family<Counter>>(std::move(name), std::move(help), "counter",
                                               std::move(label_names),
                                               [] { return std::make_unique<Counter>(); }));
}

Family<Gauge>& Registry::AddGauge(std::string name, std::string help,
                                  std::vector<std::string> label_names) {
  return Add(std::make_unique<Family<Gauge>>(std::move(name), std::move(help), "gauge",
                                             std::move(label_names),
                                             [] { return std::make_unique<Gauge>(); }));
}

Family<Histogram>& Registry::AddHistogram(std::string name, std::string help,
                                          std::vector<std::string> label_names,
                                          std::vector<double> bounds) {
  return Add(std::make_unique<Family<Histogram>>(
      std::move(name), std::move(help), "histogram", std::move(label_names),
      [bounds = std::move(bounds)] { return std::make_unique<Histogram>(bounds); }));
}

void Registry::OnCollect(std::function<void()> hook) {
  absl::MutexLock lock(&mu_);
  hooks_.push_back(std::move(hook));
}

std::string Registry::Expose() {
  absl::MutexLock collect(&collect_mu_);
  std::vector<std::function<void()>> hooks;
  {
    absl::MutexLock lock(&mu_);
    hooks = hooks_;
  }
  for (const std::function<void()>& hook : hooks) hook();  // without mu_: they take their own
  std::string out;
  absl::MutexLock lock(&mu_);
  for (const std::unique_ptr<FamilyBase>& f : families_) f->Write(out);
  return out;
}

namespace {

// The fields of /proc/self/stat after the command name (which may hold spaces and
// parentheses, hence from the last ')'); field 3 of proc(5), the state, is [0].
std::vector<std::string> StatFields() {
  absl::StatusOr<std::string> stat = ReadSmallFile("/proc/self/stat", 1 << 16);
  if (!stat.ok()) return {};
  const size_t close = stat->rfind(')');
  if (close == std::string::npos) return {};
  return absl::StrSplit(absl::string_view(*stat).substr(close + 1), ' ', absl::SkipEmpty());
}

double Field(const std::vector<std::string>& fields, int proc5_number) {
  double v = 0;
  const size_t i = static_cast<size_t>(proc5_number - 3);
  if (i >= fields.size() || !absl::SimpleAtod(fields[i], &v)) return 0;
  return v;
}

// The machine's boot time in seconds since the epoch (btime of /proc/stat).
double BootTime() {
  absl::StatusOr<std::string> stat = ReadSmallFile("/proc/stat", 1 << 20);
  if (!stat.ok()) return 0;
  for (absl::string_view line : absl::StrSplit(*stat, '\n')) {
    double v = 0;
    if (absl::ConsumePrefix(&line, "btime ") && absl::SimpleAtod(line, &v)) return v;
  }
  return 0;
}

}  // namespace

void AddProcessMetrics(Registry& r) {
  Counter& cpu = r.AddCounter("process_cpu_seconds_total",
                              "User and system CPU time this process has used, in seconds.")
                     .With({});
  Gauge& rss =
      r.AddGauge("process_resident_memory_bytes", "Resident memory size in bytes.").With({});
  Gauge& vsize =
      r.AddGauge("process_virtual_memory_bytes", "Virtual memory size in bytes.").With({});
  Gauge& start = r.AddGauge("process_start_time_seconds",
                            "When the process started, in seconds since the Unix epoch.")
                     .With({});
  Gauge& fds = r.AddGauge("process_open_fds", "Open file descriptors.").With({});
  Gauge& threads = r.AddGauge("process_threads", "Threads of the process.").With({});
  const double ticks = static_cast<double>(sysconf(_SC_CLK_TCK));
  const double page = static_cast<double>(sysconf(_SC_PAGESIZE));
  const double boot = BootTime();
  r.OnCollect([&cpu, &rss, &vsize, &start, &fds, &threads, ticks, page, boot] {
    const std::vector<std::string> f = StatFields();
    if (f.empty()) return;
    // proc(5): 14 utime, 15 stime (clock ticks), 20 num_threads, 22 starttime (ticks after
    // boot), 23 vsize (bytes), 24 rss (pages).
    cpu.Set((Field(f, 14) + Field(f, 15)) / ticks);
    threads.Set(Field(f, 20));
    start.Set(boot + Field(f, 22) / ticks);
    vsize.Set(Field(f, 23));
    rss.Set(Field(f, 24) * page);
    std::error_code ec;
    int open = 0;
    for (auto it = std::filesystem::directory_iterator("/proc/self/fd", ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
      ++open;
    }
    fds.Set(open);
  });
}

}  // namespace mural::metrics
