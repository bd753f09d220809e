#include "coordinator/coordinator.h"

#include <algorithm>
#include <deque>
#include <iostream>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "base/quote.h"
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
  // Results were committed before this run started (a resumed job): look each task up in
  // the store before leasing it.
  bool has_stored = false;
  std::map<std::pair<int, int>, std::string> rl_versions;  // (k, member) -> its last plan version
  // (k, member) -> the deltas that made its last versions, oldest first
  std::map<std::pair<int, int>, std::deque<mural::v1::PlanDelta>> rl_deltas;
  std::map<experiment::Phase, std::pair<int, int>> progress;  // phase -> (done, total)
  // (phase, opponent count) -> trials done, of them successes
  std::map<std::pair<experiment::Phase, int>, std::pair<int, int>> by_count;
  std::vector<mural::v1::Job::CaseCount> cases;  // of the merged plan
  absl::Time started;                            // when this process began running it
  int64_t run_here = 0;  // trials whose results workers sent since `started`
  JobState state = JobState::JOB_STATE_SUBMITTED;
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
  absl::StatusOr<experiment::ChainRun> RunChain(const experiment::ChainSegment& segment,
                                                const std::function<void(size_t)>& done) override {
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
                  {{experiment::Phase::PHASE_RL, q.opponents, at, q.plans}, count, count, from});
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

  // Each plan version of a batch, named once. An RL plan that a delta makes from the version
  // its chain's previous task used is named by that delta (a few counts, no printing: the
  // workers apply it to the base they hold); any other plan is printed and named by its
  // text's hash.
  struct Version {
    std::string hash, text;      // text: empty for a delta version (printed on demand)
    mural::v1::PlanDelta delta;  // base_hash empty: no delta
    const plans::Plan* live = nullptr;
    int k = 0, member = -1;  // an RL chain's member, or -1
  };
  using Versions = std::map<const plans::Plan*, Version>;

  // Step 1, outside the lock but for reading the chains' last versions: name the versions.
  Versions NameVersions(const std::vector<TaskSpec>& specs) {
    Versions versions;
    std::map<std::pair<int, int>, std::string> bases;  // (k, member) -> last version's hash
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
        if (q.phase == experiment::Phase::PHASE_RL) {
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
        if (v.member >= 0) bases[{v.k, v.member}] = v.hash;
      }
    }
    return versions;
  }

  // Step 2, outside the lock: the results a resumed job already holds, per task (all of a
  // task's trials were committed together, so a task is stored whole or not at all).
  std::vector<std::optional<std::vector<experiment::TrialResult>>> Restore(
      const std::vector<TaskSpec>& specs) {
    std::vector<std::optional<std::vector<experiment::TrialResult>>> out(specs.size());
    if (!run_->has_stored) return out;
    for (size_t t = 0; t < specs.size(); ++t) {
      const experiment::TrialRequest& q = specs[t].q;
      absl::StatusOr<std::vector<std::string>> rows =
          c_->store_->ResultRun(run_->id, q.phase, q.opponents, q.index, specs[t].count);
      if (!rows.ok() || static_cast<int>(rows->size()) != specs[t].count) continue;
      std::vector<experiment::TrialResult> stored;
      for (const std::string& row : *rows) {
        mural::v1::TrialResult p;
        if (!p.ParseFromString(row)) break;
        absl::StatusOr<experiment::TrialResult> r = experiment::FromProto(p);
        if (!r.ok()) break;
        stored.push_back(*std::move(r));
      }
      if (static_cast<int>(stored.size()) == specs[t].count) out[t] = std::move(stored);
    }
    return out;
  }

  // Step 3, under the lock: the chains move on to this batch's versions, and every task not
  // restored is queued for leasing.
  std::vector<int64_t> Enqueue(
      const std::vector<TaskSpec>& specs, const Versions& versions,
      std::vector<std::optional<std::vector<experiment::TrialResult>>>& restored,
      const std::vector<size_t>& first_slot, const std::shared_ptr<Batch>& batch)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(c_->mu_) {
    for (const auto& [plan, v] : versions) {
      if (v.member < 0) continue;
      run_->rl_versions[{v.k, v.member}] = v.hash;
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
    std::vector<int64_t> tasks;
    for (size_t t = 0; t < specs.size(); ++t) {
      const experiment::TrialRequest& q = specs[t].q;
      if (restored[t]) {
        for (int j = 0; j < specs[t].count; ++j) {
          batch->results[first_slot[t] + j] = std::move((*restored[t])[j]);
          batch->arrivals.push_back(first_slot[t] + j);
        }
        continue;
      }
      Pending pending;
      pending.job = run_;
      pending.phase = q.phase;
      pending.opponents = q.opponents;
      pending.index = q.index;
      pending.count = specs[t].count;
      pending.round = specs[t].round;
      pending.batch = batch;
      pending.slot_index = first_slot[t];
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
      c_->leases_.Add(id, /*urgent=*/q.phase == experiment::Phase::PHASE_RL);
      tasks.push_back(id);
    }
    return tasks;
  }

  absl::StatusOr<std::vector<experiment::TrialResult>> RunTasks(
      const std::vector<TaskSpec>& specs, const std::function<void(size_t)>& done) {
    size_t n = 0;
    std::vector<size_t> first_slot;
    std::vector<std::pair<experiment::Phase, int>> slot_key;  // (phase, count) of each slot
    for (const TaskSpec& t : specs) {
      first_slot.push_back(n);
      n += static_cast<size_t>(t.count);
      slot_key.resize(n, {t.q.phase, t.q.opponents});
    }
    auto batch = std::make_shared<Batch>();
    batch->results.resize(n);
    const Versions versions = NameVersions(specs);
    std::vector<std::optional<std::vector<experiment::TrialResult>>> restored = Restore(specs);
    std::vector<bool> from_store(n, false);
    for (size_t t = 0; t < specs.size(); ++t) {
      if (!restored[t]) continue;
      for (int j = 0; j < specs[t].count; ++j) from_store[first_slot[t] + j] = true;
    }
    std::vector<int64_t> tasks;
    // Every way out (done, failed, cancelled, stopping) forgets the batch's tasks: none stays
    // leasable, and a late report finds no task rather than this batch.
    absl::Cleanup forget = [&] {
      absl::MutexLock lock(&c_->mu_);
      for (int64_t id : tasks) {
        c_->leases_.Drop(id);
        c_->ErasePending(id);
      }
    };
    {
      absl::MutexLock lock(&c_->mu_);
      tasks = Enqueue(specs, versions, restored, first_slot, batch);
    }
    size_t consumed = 0;
    while (true) {
      std::vector<size_t> fresh;
      {
        absl::MutexLock lock(&c_->mu_);
        auto progress = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(c_->mu_) {
          return c_->stopping_ || run_->failed || run_->cancelled ||
                 batch->arrivals.size() > consumed;
        };
        c_->mu_.AwaitWithTimeout(absl::Condition(&progress), absl::Seconds(1));
        if (c_->stopping_) return absl::CancelledError("the coordinator is stopping");
        if (run_->cancelled) return absl::CancelledError("the job was cancelled");
        if (batch->arrivals.size() == consumed) {
          // Quiet for a second: reclaim lapsed leases, and give up on tasks out of attempts.
          c_->leases_.ExpireLeases(c_->options_.clock->Now());
          for (int64_t id : tasks) {
            if (auto f = c_->leases_.failed().find(id); f != c_->leases_.failed().end()) {
              run_->failed = true;
              run_->failure = f->second;
            }
          }
        }
        if (run_->failed) return absl::AbortedError(run_->failure);
        fresh.assign(batch->arrivals.begin() + static_cast<std::ptrdiff_t>(consumed),
                     batch->arrivals.end());
        consumed = batch->arrivals.size();
        for (size_t i : fresh) {  // the running counts and rates GetJob reports
          std::pair<int, int>& c = run_->by_count[slot_key[i]];
          ++c.first;
          c.second += batch->results[i].success ? 1 : 0;
          if (!from_store[i]) ++run_->run_here;
        }
      }
      if (done) {
        for (size_t i : fresh) done(i);
      }
      if (consumed == n) {
        absl::MutexLock lock(&c_->mu_);
        // Every slot is filled and no report writes to the batch any more.
        return std::move(batch->results);
      }
    }
  }

  Coordinator* c_;
  JobRun* run_;
};

Coordinator::Coordinator(Store* store, Options options)
    : store_(store),
      options_(options),
      leases_({options.lease, options.max_attempts, options.straggler_after}),
      next_task_(store->epoch() << 32) {}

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

bool Coordinator::FailBeyondLimits(const JobRecord& r, const experiment::Experiment& e) {
  absl::Status s = experiment::CheckTextLimits(r.spec, r.plan, options_.limits);
  if (s.ok()) s = experiment::CheckLimits(e.spec, r.scale, options_.limits);
  if (s.ok()) return false;
  RecordState(r.id, JobState::JOB_STATE_FAILED, absl::StrCat("beyond the limits: ", s.message()));
  return true;
}

absl::Status Coordinator::ResumeJobs() {
  absl::StatusOr<std::vector<JobRecord>> jobs = store_->ListJobs();
  if (!jobs.ok()) return jobs.status();
  for (const JobRecord& r : *jobs) {
    if (experiment::IsTerminal(r.state)) continue;
    absl::StatusOr<experiment::Experiment> e =
        experiment::ExperimentFromText(r.spec, r.plan, absl::StrCat("job ", r.id));
    if (!e.ok()) {
      RecordState(r.id, JobState::JOB_STATE_FAILED, e.status().message());
      continue;
    }
    if (FailBeyondLimits(r, *e)) continue;
    absl::StatusOr<int64_t> stored = store_->ResultCount(r.id);
    if (!stored.ok()) return stored.status();
    auto run = std::make_unique<JobRun>();
    run->id = r.id;
    run->spec_text = r.spec;
    run->plan_text = r.plan;
    run->e = *std::move(e);
    run->scale = r.scale;
    run->started = options_.clock->Now();
    run->has_stored = *stored > 0;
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
  const experiment::Limits& limits = options_.limits;
  if (absl::Status s = experiment::CheckTextLimits(spec, plan, limits); !s.ok()) return s;
  if (scale == 0) scale = 1;  // unset on the wire
  if (!(scale > 0) || scale > 100) {
    return absl::InvalidArgumentError(absl::StrCat("scale must be in (0, 100], not ", scale));
  }
  absl::StatusOr<experiment::Experiment> e = experiment::ExperimentFromText(spec, plan, "job");
  if (!e.ok()) return absl::InvalidArgumentError(e.status().message());
  if (absl::Status s = experiment::CheckLimits(e->spec, scale, limits); !s.ok()) return s;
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
  run->started = options_.clock->Now();
  run->state = JobState::JOB_STATE_SUBMITTED;
  absl::MutexLock lock(&mu_);
  JobRun* raw = run.get();
  runs_[*id] = std::move(run);
  raw->thread = std::thread([this, raw] { RunJob(raw); });
  record.id = *id;
  return Describe(record);
}

void Coordinator::RunJob(JobRun* run) {
  RemoteExecutor executor(this, run);
  auto set_state = [&](JobState state, absl::string_view reason = "") {
    if (run->state == state) return;
    run->state = state;
    RecordState(run->id, state, reason);
  };
  {
    absl::MutexLock lock(&mu_);
    set_state(JobState::JOB_STATE_TRAINING);
  }
  absl::StatusOr<experiment::ExperimentRun> result = experiment::RunExperiment(
      run->e, run->scale, executor,
      [&](experiment::Phase phase, int done, int total) {
        absl::MutexLock lock(&mu_);
        run->progress[phase] = {done, total};
        if (phase == experiment::Phase::PHASE_TRAIN) {
          set_state(done == total ? JobState::JOB_STATE_MERGING : JobState::JOB_STATE_TRAINING);
        } else {
          set_state(JobState::JOB_STATE_APPLICATION);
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
    set_state(JobState::JOB_STATE_FAILED, result.status().message());
    return;
  }
  const std::vector<std::pair<std::string, std::string>> files =
      experiment::RunFiles(run->e, *result);
  for (const auto& [name, text] : files) {
    if (absl::Status s = store_->PutOutput(run->id, name, text); !s.ok()) {
      set_state(JobState::JOB_STATE_FAILED, s.message());
      return;
    }
  }
  set_state(JobState::JOB_STATE_DONE);
}

void Coordinator::RecordState(int64_t job, JobState state, absl::string_view reason) {
  // Not fatal: the job's state in memory is right, and a state the store missed is made
  // again when the job resumes (its results are stored; only the state row lags).
  if (absl::Status s = store_->SetJobState(job, state, std::string(reason)); !s.ok()) {
    std::cerr << "mural-coordinator: job " << job << ": the store did not record the state "
              << experiment::JobStateName(state) << ": " << s.message() << std::endl;
  }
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
    j.set_state(run.state);
    int64_t done = 0, total = 0;
    for (const experiment::Phase phase : experiment::kPhases) {
      auto p = run.progress.find(phase);
      if (p == run.progress.end()) continue;
      mural::v1::Job::PhaseProgress* pp = j.add_progress();
      pp->set_phase(phase);
      pp->set_done(p->second.first);
      pp->set_total(p->second.second);
    }
    const experiment::TrialCounts per_count = experiment::ScaledCounts(run.e.spec, run.scale);
    using experiment::Phase;
    for (const Phase phase : experiment::kPhases) {
      const int n = phase == Phase::PHASE_TRAIN ? per_count.training
                    : phase == Phase::PHASE_RL  ? per_count.rl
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
    const absl::Time now = options_.clock->Now();
    int active = 0;
    for (const auto& [id, w] : workers_) active += now - w.last_seen < 2 * options_.lease ? 1 : 0;
    j.set_active_workers(active);
    const double secs = absl::ToDoubleSeconds(now - run.started);
    const bool ended = experiment::IsTerminal(run.state);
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

absl::StatusOr<std::string> Coordinator::Register(const std::string& name, int cores) {
  absl::MutexLock lock(&mu_);
  const absl::Time now = options_.clock->Now();
  ExpireWorkers(now, /*force=*/true);
  if (static_cast<int>(workers_.size()) >= options_.max_workers) {
    return absl::ResourceExhaustedError(absl::StrCat("the registry holds ", workers_.size(),
                                                     " workers, its limit; try again later"));
  }
  // The epoch keeps ids apart across restarts: a worker id from before one is unknown here.
  const std::string id =
      absl::StrCat(name.empty() ? "worker" : name, "#", store_->epoch(), ".", next_worker_++);
  workers_[id] = WorkerRecord{name, cores, now};
  return id;
}

absl::Status Coordinator::Known(const std::string& worker) {
  if (workers_.count(worker)) return absl::OkStatus();
  return absl::NotFoundError(
      absl::StrCat("unknown worker ", QuoteInput(worker), ": register again"));
}

void Coordinator::Seen(const std::string& worker, int leased, int accepted) {
  auto it = workers_.find(worker);
  if (it == workers_.end()) return;
  it->second.last_seen = options_.clock->Now();
  it->second.leased += leased;
  it->second.accepted += accepted;
}

void Coordinator::ExpireWorkers(absl::Time now, bool force) {
  if (!force && now - workers_expired_ < absl::Seconds(1)) return;
  workers_expired_ = now;
  std::erase_if(workers_,
                [&](const auto& w) { return now - w.second.last_seen > options_.worker_expiry; });
}

std::vector<mural::v1::WorkerInfo> Coordinator::Workers() {
  absl::MutexLock lock(&mu_);
  const absl::Time now = options_.clock->Now();
  ExpireWorkers(now, /*force=*/true);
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
  const JobState state = it != runs_.end() ? it->second->state : r->state;
  if (experiment::IsTerminal(state)) {
    return absl::FailedPreconditionError(
        absl::StrCat("job ", id, " has already ended: ", experiment::JobStateName(state)));
  }
  const JobState cancelled = JobState::JOB_STATE_CANCELLED;
  if (absl::Status s = store_->SetJobState(id, cancelled, "cancelled by a user"); !s.ok()) {
    return s;
  }
  r->state = cancelled;
  r->reason = "cancelled by a user";
  if (it != runs_.end()) {
    it->second->cancelled = true;
    it->second->state = cancelled;
  }
  return Describe(*r);
}

absl::StatusOr<std::vector<mural::v1::Task>> Coordinator::Lease(const std::string& worker,
                                                                int max_tasks) {
  if (max_tasks < 1 || max_tasks > 256) {
    return absl::InvalidArgumentError("max_tasks must be in 1..256");
  }
  absl::MutexLock lock(&mu_);
  ExpireWorkers(options_.clock->Now(), /*force=*/false);
  if (absl::Status s = Known(worker); !s.ok()) return s;
  Seen(worker, 0, 0);  // before the long poll: no expiry may forget a worker that is asking
  workers_.at(worker).last_leased = options_.clock->Now();
  std::vector<mural::v1::Task> out;
  // One RL task per lease: a worker runs its lease's tasks one after another, and a chain
  // waits on its task (the others of the lease are run after it).
  std::vector<LeaseTable::Lease> got =
      leases_.Acquire(worker, FairShare(max_tasks), options_.clock->Now(), /*max_urgent=*/1);
  if (got.empty()) {
    // Long poll: an RL round's next trials appear moments after its last result, and a
    // worker told "nothing" would otherwise sleep through them.
    auto work = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
      return stopping_ || leases_.queued() > 0;
    };
    if (mu_.AwaitWithTimeout(absl::Condition(&work), options_.long_poll) && !stopping_ &&
        Known(worker).ok()) {
      got = leases_.Acquire(worker, FairShare(max_tasks), options_.clock->Now(), /*max_urgent=*/1);
    }
  }
  Seen(worker, static_cast<int>(got.size()), 0);
  for (const LeaseTable::Lease& l : got) {
    auto it = pending_.find(l.task);
    if (it == pending_.end()) continue;
    Pending& p = it->second;
    if (p.job->cancelled || p.job->failed) continue;  // its batch is about to drop it
    mural::v1::Task& t = out.emplace_back();
    t.set_job(p.job->id);
    t.set_task(l.task);
    t.set_attempt(l.attempt);
    t.set_token(l.token);
    t.set_phase(p.phase);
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
  // The queue split over the threads of the workers leasing lately: a worker asking for a
  // batch must not take all of a small round while others' threads idle. A claimed core
  // count weighs only while its worker leases, and at most max_counted_cores.
  const absl::Time now = options_.clock->Now();
  int64_t threads = 0;
  for (const auto& [id, w] : workers_) {
    if (now - w.last_leased < 2 * options_.lease) {
      threads += std::clamp(w.cores, 1, std::max(1, options_.max_counted_cores));
    }
  }
  const int64_t queued = static_cast<int64_t>(leases_.queued());
  const int64_t share =
      (queued + std::max<int64_t>(1, threads) - 1) / std::max<int64_t>(1, threads);
  return static_cast<int>(std::clamp<int64_t>(share, 1, max_tasks));
}

absl::Status Coordinator::Renew(const LeaseClaim& claim) {
  absl::MutexLock lock(&mu_);
  if (absl::Status s = Known(claim.worker); !s.ok()) return s;
  Seen(claim.worker, 0, 0);
  return leases_.Renew(claim, options_.clock->Now());
}

absl::Status Coordinator::Release(const LeaseClaim& claim) {
  absl::MutexLock lock(&mu_);
  if (absl::Status s = Known(claim.worker); !s.ok()) return s;
  Seen(claim.worker, 0, 0);
  return leases_.Release(claim);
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
      auto moved = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(commit_mu_) {
        return !committing_ || committed_ >= last_ticket;
      };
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

absl::StatusOr<bool> Coordinator::Report(const LeaseClaim& claim,
                                         const mural::v1::TrialResult& result) {
  return Report({{claim, {&result}}}).front();
}

std::vector<absl::StatusOr<bool>> Coordinator::Report(const std::vector<ReportIn>& reports) {
  std::vector<absl::StatusOr<bool>> out(reports.size(), false);
  // Parsed outside the lock. A result that does not parse is refused below, once its claim
  // is known to be a live lease: a stale claim must not end anyone's lease.
  std::vector<absl::StatusOr<std::vector<experiment::TrialResult>>> parsed;
  for (const ReportIn& in : reports) {
    std::vector<experiment::TrialResult> trials;
    absl::Status bad;
    for (const mural::v1::TrialResult* proto : in.results) {
      absl::StatusOr<experiment::TrialResult> r = experiment::FromProto(*proto);
      if (!r.ok()) {
        bad = absl::InvalidArgumentError(r.status().message());
        break;
      }
      trials.push_back(*std::move(r));
    }
    parsed.push_back(
        bad.ok() ? absl::StatusOr<std::vector<experiment::TrialResult>>(std::move(trials)) : bad);
  }
  std::vector<Store::NewResult> rows;
  std::vector<size_t> rows_of(reports.size(), 0);  // rows reports[i] added
  {
    absl::MutexLock lock(&mu_);
    const absl::Time now = options_.clock->Now();
    for (size_t i = 0; i < reports.size(); ++i) {
      const LeaseClaim& claim = reports[i].claim;
      if (absl::Status s = Known(claim.worker); !s.ok()) {
        out[i] = s;
        continue;
      }
      Seen(claim.worker, 0, 0);
      if (absl::Status s = leases_.Check(claim, now); !s.ok()) {
        out[i] = s;
        continue;
      }
      if (leases_.done(claim.task)) continue;  // the accepted claim again: a repeat (false)
      auto it = pending_.find(claim.task);
      if (it == pending_.end()) {  // a live lease always has its pending task
        out[i] = absl::InternalError(absl::StrCat("task ", claim.task, " is not pending"));
        continue;
      }
      const Pending& p = it->second;
      if (p.job->cancelled || p.job->failed) {  // its batch has not noticed yet
        out[i] = absl::FailedPreconditionError(absl::StrCat(
            "job ", p.job->id, " has ended: ", p.job->cancelled ? "cancelled" : "failed"));
        continue;
      }
      absl::Status misfit = parsed[i].status();
      if (misfit.ok() && parsed[i]->size() != static_cast<size_t>(p.count)) {
        misfit = absl::InvalidArgumentError(absl::StrCat("task ", claim.task, " has ", p.count,
                                                         " trials, not ", parsed[i]->size()));
      }
      for (size_t j = 0; misfit.ok() && j < parsed[i]->size(); ++j) {
        const size_t agents = (*parsed[i])[j].agents.size();
        if (static_cast<int>(agents) != p.job->e.spec.team_size()) {
          misfit = absl::InvalidArgumentError(absl::StrCat("task ", claim.task, ": a result for ",
                                                           agents, " team members, not ",
                                                           p.job->e.spec.team_size()));
        }
      }
      if (!misfit.ok()) {
        // Not the trials asked for: this lease ends and another worker gets the task.
        if (absl::Status s = leases_.Revoke(claim); !s.ok()) {  // Check passed: not expected
          out[i] = s;
          continue;
        }
        out[i] = absl::InvalidArgumentError(
            absl::StrCat(misfit.message(), "; the task is leased again"));
        continue;
      }
      absl::StatusOr<LeaseTable::Accepted> accepted = leases_.Complete(claim, now);
      if (!accepted.ok() || *accepted != LeaseTable::Accepted::kFirst) {
        out[i] = accepted.ok() ? absl::StatusOr<bool>(false) : accepted.status();
        continue;
      }
      for (size_t j = 0; j < parsed[i]->size(); ++j) {
        rows.push_back({p.job->id,
                        {p.phase, p.opponents, p.index + static_cast<int>(j)},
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
    auto it = pending_.find(reports[i].claim.task);
    if (it == pending_.end()) continue;  // its batch ended meanwhile (cancelled, failed)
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
      p.batch->results[p.slot_index + j] = std::move((*parsed[i])[j]);
      p.batch->arrivals.push_back(p.slot_index + j);
    }
    Seen(reports[i].claim.worker, 0, static_cast<int>(rows_of[i]));
    ErasePending(reports[i].claim.task);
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
  if (it == plans_.end()) return absl::NotFoundError(absl::StrCat("no plan ", QuoteInput(hash)));
  // A delta version is printed when a worker without its base asks; its chain does not move
  // on while a trial that uses it is pending.
  if (it->second.text.empty()) it->second.text = plans::PrintPlan(*it->second.live);
  return it->second.text;
}

}  // namespace mural::coordinator
