#include "coordinator/coordinator.h"

#include <algorithm>
#include <deque>

#include "absl/strings/str_cat.h"
#include "experiment/report.h"
#include "experiment/trial_result.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "plans/printer.h"
#include "plans/stats.h"

namespace mural::coordinator {

// RL deltas a task carries per member: a worker that missed up to this many of its chain's
// tasks still makes the plan from a base it holds. Bounded in agent results too, so tasks
// of long chain pieces stay small (the newest delta is always kept).
constexpr size_t kDeltaHistory = 16;
constexpr int kDeltaHistoryResults = 512;

struct Coordinator::JobRun {
  int64_t id = 0;
  std::string spec_text, plan_text;
  experiment::Experiment e;
  double scale = 1;
  std::map<ResultKey, std::string> stored;  // results committed before this run started
  std::map<std::pair<int, int>, std::string> rl_versions;  // (k, member) -> its last plan version
  // (k, member) -> the deltas that made its last versions, oldest first
  std::map<std::pair<int, int>, std::deque<mural::v1::PlanDelta>> rl_deltas;
  std::map<std::string, std::pair<int, int>> progress;  // phase -> (done, total)
  // (phase, opponent count) -> trials done, of them successes
  std::map<std::pair<std::string, int>, std::pair<int, int>> by_count;
  std::vector<mural::v1::Job::CaseCount> cases;  // of the merged plan
  absl::Time started = absl::Now();
  int64_t run_here = 0;  // trials whose results workers sent since `started`
  std::string state;
  bool failed = false;
  bool cancelled = false;
  std::string failure;
  std::thread thread;
};

// The driver's executor: stored results first, the rest leased to workers.
class Coordinator::RemoteExecutor : public experiment::Executor {
 public:
  RemoteExecutor(Coordinator* c, JobRun* run) : c_(c), run_(run) {}

  // Consecutive trials of a phase and count (same plans) go into tasks of up to task_trials.
  absl::StatusOr<std::vector<experiment::TrialResult>> Run(
      const std::vector<experiment::TrialRequest>& requests,
      const std::function<void(size_t)>& done) override {
    const int per_task = std::max(1, c_->options_.task_trials);
    std::vector<TaskSpec> specs;
    std::vector<std::vector<size_t>> members;  // the requests of each spec, in trial order
    std::map<std::pair<experiment::Phase, int>, size_t> open;  // (phase, k) -> growing spec
    for (size_t i = 0; i < requests.size(); ++i) {
      const experiment::TrialRequest& q = requests[i];
      auto it = open.find({q.phase, q.opponents});
      if (it != open.end()) {
        TaskSpec& t = specs[it->second];
        if (t.count < per_task && t.q.index + t.count == q.index && t.q.plans == q.plans) {
          ++t.count;
          t.round = t.count;  // outside RL a round means nothing: one "round" of all
          members[it->second].push_back(i);
          continue;
        }
      }
      open[{q.phase, q.opponents}] = specs.size();
      specs.push_back({q});
      members.push_back({i});
    }
    std::vector<size_t> request_of;  // slot -> request
    for (const std::vector<size_t>& m : members)
      request_of.insert(request_of.end(), m.begin(), m.end());
    absl::StatusOr<std::vector<experiment::TrialResult>> by_slot =
        RunTasks(specs, [&](size_t slot) {
          if (done) done(request_of[slot]);
        });
    if (!by_slot.ok()) return by_slot.status();
    std::vector<experiment::TrialResult> out(requests.size());
    for (size_t slot = 0; slot < request_of.size(); ++slot) {
      out[request_of[slot]] = std::move((*by_slot)[slot]);
    }
    return out;
  }

  // An RL chain in pieces of rl_task_trials (whole rounds): each piece is one task, run by
  // one worker round after round, so the chain waits on a round trip per piece, not per
  // trial. The next piece's plans are this one's with its results applied, here as there.
  absl::StatusOr<std::vector<experiment::TrialResult>> RunChain(
      const experiment::ChainSegment& segment, const std::function<void(size_t)>& done) override {
    const int round = std::max(1, segment.round_size);
    const int per_task = std::max(1, c_->options_.rl_task_trials);
    // Small rounds: several whole rounds per task. Large rounds: a round at a time, cut into
    // tasks of per_task trials that run at once (a round's trials share one plan state).
    // RunChainRounds advances the plans piece by piece, as the workers do round by round.
    experiment::ChainSegment pieces = segment;
    pieces.round_size = round >= per_task ? round : (per_task / round) * round;
    std::vector<std::vector<experiment::AgentResult>> delta;  // the last piece's, per member
    return experiment::RunChainRounds(
        pieces,
        [&](const std::vector<experiment::TrialRequest>& piece,
            size_t offset) -> absl::StatusOr<std::vector<experiment::TrialResult>> {
          const experiment::TrialRequest& q = piece.front();
          const int len = static_cast<int>(piece.size());
          const auto* from = offset > 0 ? &delta : nullptr;
          std::vector<TaskSpec> specs;
          if (round >= per_task) {
            for (int at = q.index; at < q.index + len; at += per_task) {
              const int count = std::min(per_task, q.index + len - at);
              specs.push_back(
                  {{experiment::Phase::kRL, q.opponents, at, q.plans}, count, count, from});
            }
          } else {
            specs.push_back({q, len, round, from});
          }
          absl::StatusOr<std::vector<experiment::TrialResult>> results =
              RunTasks(specs, [&](size_t i) {
                if (done) done(offset + i);
              });
          if (!results.ok()) return results.status();
          delta.assign(q.plans.size(), {});
          for (const experiment::TrialResult& r : *results) {
            for (size_t m = 0; m < r.agents.size() && m < q.plans.size(); ++m) {
              experiment::AgentResult applied = r.agents[m];
              applied.cases.clear();  // RL results have none; the counts are what matter
              delta[m].push_back(std::move(applied));
            }
          }
          return results;
        });
  }

 private:
  // A task: `count` trials from q.index of q's phase and count (more than one only for an
  // RL chain piece, in rounds of `round`). RL: `delta` is how q.plans follow from the
  // plans of the chain's previous task (null for the chain's first).
  struct TaskSpec {
    experiment::TrialRequest q;
    int count = 1;
    int round = 1;
    const std::vector<std::vector<experiment::AgentResult>>* delta = nullptr;
  };

  absl::StatusOr<std::vector<experiment::TrialResult>> RunTasks(
      const std::vector<TaskSpec>& specs, const std::function<void(size_t)>& done) {
    size_t n = 0;
    std::vector<size_t> first_slot;
    std::vector<std::pair<std::string, int>> slot_key;  // (phase, count) of each slot
    std::vector<bool> from_store;                       // filled from a stored result
    for (const TaskSpec& t : specs) {
      first_slot.push_back(n);
      n += static_cast<size_t>(t.count);
      slot_key.resize(n, {experiment::PhaseName(t.q.phase), t.q.opponents});
    }
    from_store.resize(n, false);
    std::vector<experiment::TrialResult> results(n);
    std::vector<size_t> arrivals;  // filled slots, in arrival order (guarded by mu_)
    std::vector<int64_t> tasks;
    // Each plan version of the batch named once. An RL plan that a delta makes from the
    // version its chain's previous task used is named by that delta (a few counts, no
    // printing: the workers apply it to the base they hold); any other plan is printed and
    // named by its text's hash. Outside the lock, but for reading the chains' last versions.
    struct Version {
      std::string hash, text;      // text: empty for a delta version (printed on demand)
      mural::v1::PlanDelta delta;  // base_hash empty: no delta
      const plans::Plan* live = nullptr;
      int k = 0, member = -1;  // an RL chain's member, or -1
    };
    std::map<const plans::Plan*, Version> versions;
    std::map<std::pair<int, int>, std::string> bases;    // (k, member) -> last version's hash
    std::map<std::pair<int, int>, std::string> touched;  // the chains this batch moves on
    {
      absl::MutexLock lock(&c_->mu_);
      for (const auto& [key, hash] : run_->rl_versions) bases[key] = hash;
    }
    for (const TaskSpec& spec : specs) {
      const experiment::TrialRequest& q = spec.q;
      for (size_t m = 0; m < q.plans.size(); ++m) {
        auto [it, fresh] = versions.try_emplace(q.plans[m]);
        if (!fresh) continue;
        Version& v = it->second;
        v.live = q.plans[m];
        if (q.phase == experiment::Phase::kRL) {
          v.k = q.opponents;
          v.member = static_cast<int>(m);
        }
        auto base = bases.find({v.k, v.member});
        if (v.member >= 0 && spec.delta && m < spec.delta->size() && base != bases.end()) {
          v.delta.set_member(static_cast<int>(m));
          v.delta.set_base_hash(base->second);
          for (const experiment::AgentResult& a : (*spec.delta)[m]) {
            *v.delta.add_applied() = experiment::ToProto(a);
          }
          std::string bytes;
          {
            google::protobuf::io::StringOutputStream stream(&bytes);
            google::protobuf::io::CodedOutputStream coded(&stream);
            coded.SetSerializationDeterministic(true);
            v.delta.SerializeToCodedStream(&coded);
          }
          v.hash = plans::TextHash(
              absl::StrCat("delta job ", run_->id, " k ", v.k, " member ", m, "\n", bytes));
          v.delta.set_result_hash(v.hash);
        } else {
          v.text = plans::PrintPlan(*v.live);
          v.hash = plans::TextHash(v.text);
        }
        if (v.member >= 0) {
          bases[{v.k, v.member}] = v.hash;
          touched[{v.k, v.member}] = v.hash;
        }
      }
    }
    {
      absl::MutexLock lock(&c_->mu_);
      for (const auto& [key, hash] : touched) run_->rl_versions[key] = hash;
      for (const auto& [plan, v] : versions) {
        if (v.member < 0) continue;
        std::deque<mural::v1::PlanDelta>& history = run_->rl_deltas[{v.k, v.member}];
        if (v.delta.base_hash().empty()) {
          history.clear();  // a whole version: workers fetch it
          continue;
        }
        history.push_back(v.delta);
        int results = 0;
        for (const mural::v1::PlanDelta& d : history) results += d.applied_size();
        while (history.size() > kDeltaHistory ||
               (history.size() > 1 && results > kDeltaHistoryResults)) {
          results -= history.front().applied_size();
          history.pop_front();
        }
      }
      for (size_t t = 0; t < specs.size(); ++t) {
        const experiment::TrialRequest& q = specs[t].q;
        const std::string phase = experiment::PhaseName(q.phase);
        // Stored (a restart): every trial of the task was committed together.
        std::vector<experiment::TrialResult> stored;
        for (int j = 0; j < specs[t].count; ++j) {
          auto it = run_->stored.find(ResultKey{phase, q.opponents, q.index + j});
          if (it == run_->stored.end()) break;
          mural::v1::TrialResult p;
          if (!p.ParseFromString(it->second)) break;
          absl::StatusOr<experiment::TrialResult> r = experiment::FromProto(p);
          if (!r.ok()) break;
          stored.push_back(*std::move(r));
        }
        if (static_cast<int>(stored.size()) == specs[t].count) {
          for (int j = 0; j < specs[t].count; ++j) {
            results[first_slot[t] + j] = std::move(stored[j]);
            arrivals.push_back(first_slot[t] + j);
            from_store[first_slot[t] + j] = true;
          }
          continue;
        }
        Pending pending;
        pending.job = run_;
        pending.key_phase = phase;
        pending.opponents = q.opponents;
        pending.index = q.index;
        pending.count = specs[t].count;
        pending.round = specs[t].round;
        pending.slot = &results[first_slot[t]];
        pending.slot_index = first_slot[t];
        pending.arrivals = &arrivals;
        for (const plans::Plan* plan : q.plans) {
          const Version& v = versions.at(plan);
          if (!c_->plans_.count(v.hash)) c_->plans_[v.hash] = {v.text, v.live};
          pending.plan_hashes.push_back(v.hash);
          if (v.member < 0) continue;
          for (const mural::v1::PlanDelta& d : run_->rl_deltas[{v.k, v.member}]) {
            pending.plan_deltas.push_back(d);
          }
        }
        const int64_t id = c_->next_task_++;
        for (const std::string& h : pending.plan_hashes) ++c_->plan_refs_[h];
        c_->pending_[id] = std::move(pending);
        // RL chains wait on every task; retrieval and search only fill the time.
        c_->leases_.Add(id, /*urgent=*/q.phase == experiment::Phase::kRL);
        tasks.push_back(id);
      }
    }
    size_t consumed = 0;
    while (true) {
      std::vector<size_t> fresh;
      {
        absl::MutexLock lock(&c_->mu_);
        auto progress = [&] {
          return c_->stopping_ || run_->failed || run_->cancelled || arrivals.size() > consumed;
        };
        c_->mu_.AwaitWithTimeout(absl::Condition(&progress), absl::Seconds(1));
        if (c_->stopping_) return absl::CancelledError("the coordinator is stopping");
        if (run_->cancelled) {
          for (int64_t id : tasks) {
            c_->leases_.Drop(id);
            c_->ErasePending(id);
          }
          return absl::CancelledError("the job was cancelled");
        }
        if (arrivals.size() == consumed) {
          // Quiet for a second: reclaim lapsed leases, and give up on tasks out of attempts.
          c_->leases_.ExpireLeases(absl::Now());
          for (int64_t id : tasks) {
            if (auto f = c_->leases_.failed().find(id); f != c_->leases_.failed().end()) {
              run_->failed = true;
              run_->failure = f->second;
            }
          }
        }
        if (run_->failed) return absl::AbortedError(run_->failure);
        fresh.assign(arrivals.begin() + static_cast<std::ptrdiff_t>(consumed), arrivals.end());
        consumed = arrivals.size();
        for (size_t i : fresh) {  // the running counts and rates GetJob reports
          std::pair<int, int>& c = run_->by_count[slot_key[i]];
          ++c.first;
          c.second += results[i].success ? 1 : 0;
          if (!from_store[i]) ++run_->run_here;
        }
      }
      if (done) {
        for (size_t i : fresh) done(i);
      }
      if (consumed == n) return results;
    }
  }

  Coordinator* c_;
  JobRun* run_;
};

Coordinator::Coordinator(Store* store, Options options)
    : store_(store),
      options_(options),
      leases_({options.lease, options.max_attempts, options.straggler_after}) {}

Coordinator::~Coordinator() {
  std::vector<std::thread> threads;
  {
    absl::MutexLock lock(&mu_);
    stopping_ = true;
    for (auto& [id, run] : runs_) threads.push_back(std::move(run->thread));
  }
  for (std::thread& t : threads) {
    if (t.joinable()) t.join();
  }
}

absl::Status Coordinator::ResumeJobs() {
  absl::StatusOr<std::vector<JobRecord>> jobs = store_->ListJobs();
  if (!jobs.ok()) return jobs.status();
  for (const JobRecord& r : *jobs) {
    if (r.state == "done" || r.state == "failed" || r.state == "cancelled") continue;
    absl::StatusOr<experiment::Experiment> e =
        experiment::ExperimentFromText(r.spec, r.plan, absl::StrCat("job ", r.id));
    if (!e.ok()) {
      (void)store_->SetJobState(r.id, "failed", std::string(e.status().message()));
      continue;
    }
    absl::StatusOr<std::map<ResultKey, std::string>> stored = store_->Results(r.id);
    if (!stored.ok()) return stored.status();
    auto run = std::make_unique<JobRun>();
    run->id = r.id;
    run->spec_text = r.spec;
    run->plan_text = r.plan;
    run->e = *std::move(e);
    run->scale = r.scale;
    run->stored = *std::move(stored);
    run->state = r.state;
    absl::MutexLock lock(&mu_);
    JobRun* raw = run.get();
    runs_[r.id] = std::move(run);
    raw->thread = std::thread([this, raw] { RunJob(raw); });
  }
  return absl::OkStatus();
}

absl::StatusOr<mural::v1::Job> Coordinator::Submit(const std::string& spec, const std::string& plan,
                                                   double scale) {
  if (spec.size() > options_.max_spec_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("the spec is over ", options_.max_spec_bytes, " bytes"));
  }
  if (plan.size() > options_.max_plan_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("the plan is over ", options_.max_plan_bytes, " bytes"));
  }
  if (scale == 0) scale = 1;
  if (!(scale > 0) || scale > 100) {
    return absl::InvalidArgumentError(absl::StrCat("scale must be in (0, 100], not ", scale));
  }
  absl::StatusOr<experiment::Experiment> e = experiment::ExperimentFromText(spec, plan, "job");
  if (!e.ok()) return absl::InvalidArgumentError(e.status().message());
  JobRecord record;
  record.spec = spec;
  record.plan = plan;
  record.scale = scale;
  absl::StatusOr<int64_t> id = store_->CreateJob(record);
  if (!id.ok()) return id.status();
  if (absl::Status s = store_->PutOutput(*id, "skeletal.mpl", plans::PrintPlan(e->plan)); !s.ok()) {
    return s;
  }
  auto run = std::make_unique<JobRun>();
  run->id = *id;
  run->spec_text = spec;
  run->plan_text = plan;
  run->e = *std::move(e);
  run->scale = scale;
  run->state = "submitted";
  absl::MutexLock lock(&mu_);
  JobRun* raw = run.get();
  runs_[*id] = std::move(run);
  raw->thread = std::thread([this, raw] { RunJob(raw); });
  record.id = *id;
  return Describe(record);
}

void Coordinator::RunJob(JobRun* run) {
  RemoteExecutor executor(this, run);
  auto set_state = [&](const std::string& state) {
    if (run->state == state) return;
    run->state = state;
    (void)store_->SetJobState(run->id, state);
  };
  {
    absl::MutexLock lock(&mu_);
    set_state("training");
  }
  absl::StatusOr<experiment::ExperimentRun> result = experiment::RunExperiment(
      run->e, run->scale, executor,
      [&](experiment::Phase phase, int done, int total) {
        absl::MutexLock lock(&mu_);
        run->progress[experiment::PhaseName(phase)] = {done, total};
        if (phase == experiment::Phase::kTraining) {
          set_state(done == total ? "merging" : "training");
        } else {
          set_state("application");
        }
      },
      [&](const plans::Plan& merged) {
        const plans::PlanStats stats = plans::ComputeStats(merged);
        absl::MutexLock lock(&mu_);
        run->cases.clear();
        for (const plans::RoleStats& r : stats.rows) {
          mural::v1::Job::CaseCount& c = run->cases.emplace_back();
          c.set_step(r.step);
          c.set_role(r.role);
          c.set_count(r.cases);
        }
      });
  absl::MutexLock lock(&mu_);
  if (!result.ok()) {
    if (stopping_) return;       // resumed on the next start
    if (run->cancelled) return;  // Cancel stored the state
    run->state = "failed";
    (void)store_->SetJobState(run->id, "failed", std::string(result.status().message()));
    return;
  }
  const std::vector<std::pair<std::string, std::string>> files =
      experiment::RunFiles(run->e, *result);
  for (const auto& [name, text] : files) {
    if (absl::Status s = store_->PutOutput(run->id, name, text); !s.ok()) {
      run->state = "failed";
      (void)store_->SetJobState(run->id, "failed", std::string(s.message()));
      return;
    }
  }
  run->state = "done";
  (void)store_->SetJobState(run->id, "done");
}

mural::v1::Job Coordinator::Describe(const JobRecord& r) {
  mural::v1::Job j;
  j.set_id(r.id);
  j.set_state(r.state);
  j.set_reason(r.reason);
  j.set_scale(r.scale);
  auto it = runs_.find(r.id);
  if (it != runs_.end()) {
    const JobRun& run = *it->second;
    j.set_name(run.e.spec.name());
    j.set_plan(run.e.plan.name);
    for (const auto& t : run.e.spec.team()) j.add_roles(t.role());
    for (int k : run.e.spec.opponent_counts()) j.add_opponent_counts(k);
    if (!run.state.empty()) j.set_state(run.state);
    int64_t done = 0, total = 0;
    for (const experiment::Phase ph : experiment::kPhases) {
      const char* phase = experiment::PhaseName(ph);
      auto p = run.progress.find(phase);
      if (p == run.progress.end()) continue;
      mural::v1::Job::PhaseProgress* pp = j.add_progress();
      pp->set_phase(phase);
      pp->set_done(p->second.first);
      pp->set_total(p->second.second);
    }
    const experiment::TrialCounts per_count = experiment::ScaledCounts(run.e.spec, run.scale);
    using experiment::Phase;
    for (const Phase p : experiment::kPhases) {
      const char* phase = experiment::PhaseName(p);
      const int n = p == Phase::kTraining ? per_count.training
                    : p == Phase::kRL     ? per_count.rl
                                          : per_count.test;
      for (int k : run.e.spec.opponent_counts()) {
        total += n;
        auto it = run.by_count.find({phase, k});
        if (it == run.by_count.end()) continue;
        mural::v1::Job::CountProgress* c = j.add_counts();
        c->set_phase(phase);
        c->set_opponents(k);
        c->set_done(it->second.first);
        c->set_total(n);
        c->set_successes(it->second.second);
        done += it->second.first;
      }
    }
    for (const mural::v1::Job::CaseCount& c : run.cases) *j.add_cases() = c;
    const absl::Time now = absl::Now();
    int active = 0;
    for (const auto& [id, w] : workers_) active += now - w.last_seen < 2 * options_.lease ? 1 : 0;
    j.set_active_workers(active);
    const double secs = absl::ToDoubleSeconds(now - run.started);
    const bool ended = run.state == "done" || run.state == "failed" || run.state == "cancelled";
    if (secs > 0 && run.run_here > 0) {
      j.set_trials_per_second(static_cast<double>(run.run_here) / secs);
      if (!ended) j.set_eta_seconds(static_cast<double>(total - done) / j.trials_per_second());
    }
  }
  return j;
}

absl::StatusOr<mural::v1::Job> Coordinator::GetJob(int64_t id) {
  absl::MutexLock lock(&mu_);
  absl::StatusOr<JobRecord> r = store_->GetJob(id);
  if (!r.ok()) return r.status();
  return Describe(*r);
}

absl::StatusOr<std::vector<mural::v1::Job>> Coordinator::ListJobs() {
  absl::MutexLock lock(&mu_);
  absl::StatusOr<std::vector<JobRecord>> jobs = store_->ListJobs();
  if (!jobs.ok()) return jobs.status();
  std::vector<mural::v1::Job> out;
  for (const JobRecord& r : *jobs) out.push_back(Describe(r));
  return out;
}

absl::StatusOr<std::string> Coordinator::Output(int64_t job, const std::string& name) {
  absl::MutexLock lock(&mu_);
  if (absl::StatusOr<JobRecord> r = store_->GetJob(job); !r.ok()) return r.status();
  return store_->GetOutput(job, name);
}

std::string Coordinator::Register(const std::string& name, int cores) {
  absl::MutexLock lock(&mu_);
  const std::string id = absl::StrCat(name.empty() ? "worker" : name, "#", next_worker_++);
  workers_[id] = WorkerRecord{name, cores, absl::Now(), 0, 0};
  return id;
}

void Coordinator::Seen(const std::string& worker, int leased, int accepted) {
  auto it = workers_.find(worker);
  if (it == workers_.end()) return;  // registered before a restart: still welcome
  it->second.last_seen = absl::Now();
  it->second.leased += leased;
  it->second.accepted += accepted;
}

std::vector<mural::v1::WorkerInfo> Coordinator::Workers() {
  absl::MutexLock lock(&mu_);
  const absl::Time now = absl::Now();
  std::vector<mural::v1::WorkerInfo> out;
  for (const auto& [id, w] : workers_) {
    mural::v1::WorkerInfo& info = out.emplace_back();
    info.set_id(id);
    info.set_name(w.name);
    info.set_cores(w.cores);
    info.set_active(now - w.last_seen < 2 * options_.lease);
    info.set_last_seen_ms(absl::ToInt64Milliseconds(now - w.last_seen));
    info.set_tasks_leased(w.leased);
    info.set_results_accepted(w.accepted);
  }
  return out;
}

absl::StatusOr<mural::v1::Job> Coordinator::Cancel(int64_t id) {
  absl::MutexLock lock(&mu_);
  absl::StatusOr<JobRecord> r = store_->GetJob(id);
  if (!r.ok()) return r.status();
  auto it = runs_.find(id);
  const std::string state = it != runs_.end() ? it->second->state : r->state;
  if (state == "done" || state == "failed" || state == "cancelled") {
    return absl::FailedPreconditionError(absl::StrCat("job ", id, " has already ended: ", state));
  }
  if (absl::Status s = store_->SetJobState(id, "cancelled", "cancelled by a user"); !s.ok()) {
    return s;
  }
  r->state = "cancelled";
  r->reason = "cancelled by a user";
  if (it != runs_.end()) {
    it->second->cancelled = true;
    it->second->state = "cancelled";
  }
  return Describe(*r);
}

absl::StatusOr<std::vector<mural::v1::Task>> Coordinator::Lease(const std::string& worker,
                                                                int max_tasks) {
  if (max_tasks < 1 || max_tasks > 256) {
    return absl::InvalidArgumentError("max_tasks must be in 1..256");
  }
  absl::MutexLock lock(&mu_);
  std::vector<mural::v1::Task> out;
  // One RL task per lease: a worker runs its lease's tasks one after another, and a chain
  // waits on its task (the others of the lease are run after it).
  std::vector<LeaseTable::Lease> got =
      leases_.Acquire(worker, FairShare(max_tasks), absl::Now(), /*max_urgent=*/1);
  if (got.empty()) {
    // Long poll: an RL round's next trials appear moments after its last result, and a
    // worker told "nothing" would otherwise sleep through them.
    auto work = [&] { return stopping_ || leases_.queued() > 0; };
    if (mu_.AwaitWithTimeout(absl::Condition(&work), options_.long_poll) && !stopping_) {
      got = leases_.Acquire(worker, FairShare(max_tasks), absl::Now(), /*max_urgent=*/1);
    }
  }
  Seen(worker, static_cast<int>(got.size()), 0);
  for (const LeaseTable::Lease& l : got) {
    auto it = pending_.find(l.task);
    if (it == pending_.end()) continue;
    Pending& p = it->second;
    p.worker = worker;
    mural::v1::Task& t = out.emplace_back();
    t.set_job(p.job->id);
    t.set_task(l.task);
    t.set_attempt(l.attempt);
    t.set_token(l.token);
    t.set_phase(p.key_phase);
    t.set_opponents(p.opponents);
    t.set_index(p.index);
    for (const std::string& h : p.plan_hashes) t.add_plan_hashes(h);
    for (const mural::v1::PlanDelta& d : p.plan_deltas) *t.add_plan_deltas() = d;
    if (p.count > 1) {
      t.set_count(p.count);
      t.set_round_size(p.round);
    }
    t.set_spec(p.job->spec_text);
  }
  return out;
}

int Coordinator::FairShare(int max_tasks) {
  // The queue split over the threads of the workers seen lately: a worker asking for a batch
  // must not take all of a small round while others' threads idle.
  const absl::Time now = absl::Now();
  int64_t threads = 0;
  for (const auto& [id, w] : workers_) {
    if (now - w.last_seen < 2 * options_.lease) threads += std::max(1, w.cores);
  }
  const int64_t queued = static_cast<int64_t>(leases_.queued());
  const int64_t share =
      (queued + std::max<int64_t>(1, threads) - 1) / std::max<int64_t>(1, threads);
  return static_cast<int>(std::clamp<int64_t>(share, 1, max_tasks));
}

absl::Status Coordinator::Renew(int64_t task, uint64_t token) {
  absl::MutexLock lock(&mu_);
  return leases_.Renew(task, token, absl::Now());
}

absl::Status Coordinator::Release(int64_t task, uint64_t token) {
  absl::MutexLock lock(&mu_);
  return leases_.Release(task, token);
}

std::vector<absl::StatusOr<bool>> Coordinator::Commit(std::vector<Store::NewResult> rows) {
  absl::MutexLock lock(&commit_mu_);
  const uint64_t first_ticket = enqueued_ + 1;
  for (Store::NewResult& r : rows) {
    ++enqueued_;
    commit_queue_.push_back(std::move(r));
  }
  const uint64_t last_ticket = enqueued_;
  while (committed_ < last_ticket) {
    if (committing_) {
      auto moved = [&] { return !committing_ || committed_ >= last_ticket; };
      commit_mu_.Await(absl::Condition(&moved));
      continue;
    }
    // Lead: commit everything queued (tickets committed_+1 .. enqueued_).
    committing_ = true;
    std::vector<Store::NewResult> batch;
    batch.swap(commit_queue_);
    const uint64_t first = committed_ + 1, last = enqueued_;
    commit_mu_.Unlock();
    absl::StatusOr<std::vector<bool>> stored = store_->PutResults(batch);
    commit_mu_.Lock();
    for (uint64_t t = first; t <= last; ++t) {
      commit_outcomes_[t] = stored.ok() ? absl::StatusOr<bool>((*stored)[t - first])
                                        : absl::StatusOr<bool>(stored.status());
    }
    committed_ = last;
    committing_ = false;
  }
  std::vector<absl::StatusOr<bool>> outcomes;
  for (uint64_t t = first_ticket; t <= last_ticket; ++t) {
    outcomes.push_back(std::move(commit_outcomes_[t]));
    commit_outcomes_.erase(t);
  }
  return outcomes;
}

absl::StatusOr<bool> Coordinator::Report(int64_t task, uint64_t token,
                                         const mural::v1::TrialResult& result) {
  return Report({{task, token, {&result}}}).front();
}

std::vector<absl::StatusOr<bool>> Coordinator::Report(const std::vector<ReportIn>& reports) {
  std::vector<absl::StatusOr<bool>> out(reports.size(), false);
  std::vector<std::optional<std::vector<experiment::TrialResult>>> parsed(reports.size());
  for (size_t i = 0; i < reports.size(); ++i) {
    std::vector<experiment::TrialResult> trials;
    for (const mural::v1::TrialResult* proto : reports[i].results) {
      absl::StatusOr<experiment::TrialResult> r = experiment::FromProto(*proto);
      if (!r.ok()) {
        out[i] = absl::InvalidArgumentError(r.status().message());
        break;
      }
      trials.push_back(*std::move(r));
    }
    if (trials.size() == reports[i].results.size()) parsed[i] = std::move(trials);
  }
  std::vector<Store::NewResult> rows;
  std::vector<size_t> rows_of;  // rows_of[i]: how many rows reports[i] added
  {
    absl::MutexLock lock(&mu_);
    for (size_t i = 0; i < reports.size(); ++i) {
      rows_of.push_back(0);
      if (!parsed[i]) continue;
      const int64_t task = reports[i].task;
      auto it = pending_.find(task);
      if (it != pending_.end() && parsed[i]->size() != static_cast<size_t>(it->second.count)) {
        // Checked before the lease is spent: a worker that sent the wrong number may retry.
        out[i] = absl::InvalidArgumentError(absl::StrCat("task ", task, " has ", it->second.count,
                                                         " trials, not ", parsed[i]->size()));
        continue;
      }
      absl::StatusOr<LeaseTable::Accepted> accepted =
          leases_.Complete(task, reports[i].token, absl::Now());
      if (!accepted.ok()) {
        out[i] = accepted.status();
        continue;
      }
      if (*accepted == LeaseTable::Accepted::kRepeat || it == pending_.end()) continue;  // false
      Pending& p = it->second;
      bool fits = true;
      for (const experiment::TrialResult& r : *parsed[i]) {
        fits &= p.job->e.spec.team_size() == static_cast<int>(r.agents.size());
      }
      if (!fits) {
        // Not the trials we asked for; the lease is spent, so fail the job rather than hang.
        p.job->failed = true;
        p.job->failure = absl::StrCat("task ", task, ": a result for another team size");
        out[i] = absl::InvalidArgumentError(p.job->failure);
        continue;
      }
      for (size_t j = 0; j < parsed[i]->size(); ++j) {
        rows.push_back({p.job->id,
                        {p.key_phase, p.opponents, p.index + static_cast<int>(j)},
                        // checked by FromProto above; stored as it came
                        reports[i].results[j]->SerializeAsString()});
      }
      rows_of[i] = parsed[i]->size();
    }
  }
  if (rows.empty()) return out;
  // Durable before acknowledged; reports arriving meanwhile share the transaction.
  std::vector<absl::StatusOr<bool>> stored = Commit(std::move(rows));
  absl::MutexLock lock(&mu_);
  size_t row = 0;
  for (size_t i = 0; i < reports.size(); ++i) {
    if (rows_of[i] == 0) continue;
    const size_t first_row = row;
    row += rows_of[i];
    out[i] = true;
    auto it = pending_.find(reports[i].task);
    if (it == pending_.end()) continue;  // its job was cancelled meanwhile
    Pending& p = it->second;
    absl::Status failed;
    for (size_t r = first_row; r < row; ++r) {
      if (!stored[r].ok()) failed = stored[r].status();
    }
    if (!failed.ok()) {
      p.job->failed = true;
      p.job->failure = std::string(failed.message());
      out[i] = failed;
      continue;
    }
    for (size_t j = 0; j < rows_of[i]; ++j) {
      p.slot[j] = std::move((*parsed[i])[j]);
      p.arrivals->push_back(p.slot_index + j);
    }
    Seen(p.worker, 0, static_cast<int>(rows_of[i]));
    ErasePending(reports[i].task);
  }
  return out;
}

void Coordinator::ErasePending(int64_t task) {
  auto it = pending_.find(task);
  if (it == pending_.end()) return;
  // A plan version no pending trial uses is dropped (RL makes a new one every round).
  for (const std::string& h : it->second.plan_hashes) {
    if (--plan_refs_[h] == 0) {
      plan_refs_.erase(h);
      plans_.erase(h);
    }
  }
  pending_.erase(it);
}

absl::StatusOr<std::string> Coordinator::Plan(const std::string& hash) {
  absl::MutexLock lock(&mu_);
  auto it = plans_.find(hash);
  if (it == plans_.end()) return absl::NotFoundError(absl::StrCat("no plan ", hash));
  // A delta version is printed when a worker without its base asks; its chain does not move
  // on while a trial that uses it is pending.
  if (it->second.text.empty()) it->second.text = plans::PrintPlan(*it->second.live);
  return it->second.text;
}

}  // namespace mural::coordinator
