#include "coordinator/remote_executor.h"

#include <algorithm>
#include <deque>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "experiment/trial_result.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "plans/printer.h"

namespace mural::coordinator {
namespace {

// RL deltas a task carries per member: a worker that missed up to this many of its chain's
// tasks still makes the plan from a base it holds. Bounded in agent results too, so tasks
// of long chain pieces stay small (the newest delta is always kept).
constexpr size_t kDeltaHistory = 16;
constexpr int kDeltaHistoryResults = 512;

}  // namespace

absl::StatusOr<std::vector<experiment::TrialResult>> Coordinator::RemoteExecutor::Run(
    const std::vector<experiment::TrialRequest>& requests,
    const std::function<void(size_t)>& done) {
  const int per_task = std::max(1, c_->options_.task_trials);
  std::vector<TaskSpec> specs;
  std::vector<std::vector<size_t>> members;  // the requests of each spec, in trial order
  std::map<std::pair<experiment::Phase, int>, size_t> open;  // (phase, k) -> growing spec
  for (size_t i = 0; i < requests.size(); ++i) {
    const experiment::TrialRequest& q = requests[i];
    auto it = open.find({q.phase, q.opponents});
    if (it != open.end()) {
      TaskSpec& t = specs[it->second];
      if (t.count < per_task && t.q.index + t.count == q.index && t.q.plans == q.plans &&
          t.q.round == q.round) {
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
  MURAL_ASSIGN_OR_RETURN(std::vector<experiment::TrialResult> by_slot,
                         RunTasks(specs, [&](size_t slot) {
                           if (done) done(request_of[slot]);
                         }));
  std::vector<experiment::TrialResult> out(requests.size());
  for (size_t slot = 0; slot < request_of.size(); ++slot) {
    out[request_of[slot]] = std::move(by_slot[slot]);
  }
  return out;
}

absl::StatusOr<experiment::ChainRun> Coordinator::RemoteExecutor::RunChain(
    const experiment::ChainSegment& segment, const std::function<void(size_t)>& done) {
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
            specs.push_back({{experiment::Phase::PHASE_RL, q.opponents, at, q.plans, q.round},
                             count,
                             count,
                             from});
          }
        } else {
          specs.push_back({q, len, round, from});
        }
        MURAL_ASSIGN_OR_RETURN(std::vector<experiment::TrialResult> results,
                               RunTasks(specs, [&](size_t i) {
                                 if (done) done(offset + i);
                               }));
        delta.assign(q.plans.size(), {});
        for (const experiment::TrialResult& r : results) {
          for (size_t m = 0; m < r.agents.size() && m < q.plans.size(); ++m) {
            experiment::AgentResult applied = r.agents[m];
            applied.cases.clear();  // RL results have none; the counts are what matter
            delta[m].push_back(std::move(applied));
          }
        }
        return results;
      });
}

size_t Coordinator::RemoteExecutor::Parallelism() const {
  absl::MutexLock lock(&c_->mu_);
  return static_cast<size_t>(c_->LeasingThreads()) *
         static_cast<size_t>(std::max(1, c_->options_.task_trials));
}

// Step 1, outside the lock but for reading the chains' last versions.
Coordinator::RemoteExecutor::Versions Coordinator::RemoteExecutor::NameVersions(
    const std::vector<TaskSpec>& specs) {
  Versions versions;
  std::map<std::pair<int, int>, std::string> bases;  // (k, member) -> last version's hash
  {
    absl::MutexLock lock(&c_->mu_);
    for (const auto& [key, hash] : c_->LiveOf(run_).rl_versions) bases[key] = hash;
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

// Step 2, outside the lock: all of a task's trials were committed together, so a task is
// stored whole or not at all.
Coordinator::RemoteExecutor::Restored Coordinator::RemoteExecutor::Restore(
    const std::vector<TaskSpec>& specs) {
  Restored out(specs.size());
  if (!run_->has_stored) return out;
  for (size_t t = 0; t < specs.size(); ++t) {
    const experiment::TrialRequest& q = specs[t].q;
    absl::StatusOr<std::vector<std::string>> rows =
        c_->store_->ResultRun(run_->id, q.phase, q.round, q.opponents, q.index, specs[t].count);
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

void Coordinator::RemoteExecutor::AdvanceChains(const Versions& versions) {
  JobLive& live = c_->LiveOf(run_);
  for (const auto& [plan, v] : versions) {
    if (v.member < 0) continue;
    live.rl_versions[{v.k, v.member}] = v.hash;
    std::deque<mural::v1::PlanDelta>& history = live.rl_deltas[{v.k, v.member}];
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
}

// Step 3, under the lock: restored tasks fill their slots; the others are queued.
std::vector<int64_t> Coordinator::RemoteExecutor::Enqueue(const std::vector<TaskSpec>& specs,
                                                          const Versions& versions,
                                                          Restored& restored, const Layout& layout,
                                                          const std::shared_ptr<Batch>& batch) {
  AdvanceChains(versions);
  std::vector<int64_t> tasks;
  for (size_t t = 0; t < specs.size(); ++t) {
    const experiment::TrialRequest& q = specs[t].q;
    if (restored[t]) {
      for (int j = 0; j < specs[t].count; ++j) {
        batch->results[layout.first_slot[t] + j] = std::move((*restored[t])[j]);
        batch->arrivals.push_back(layout.first_slot[t] + j);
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
    pending.refine_round = q.round;
    pending.batch = batch;
    pending.slot_index = layout.first_slot[t];
    for (const plans::Plan* plan : q.plans) {
      const Version& v = versions.at(plan);
      if (!c_->plans_.count(v.hash)) c_->plans_[v.hash] = {v.text, v.live};
      pending.plan_hashes.push_back(v.hash);
      if (v.member < 0) continue;
      for (const mural::v1::PlanDelta& d : c_->LiveOf(run_).rl_deltas[{v.k, v.member}]) {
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

absl::StatusOr<std::vector<experiment::TrialResult>> Coordinator::RemoteExecutor::RunTasks(
    const std::vector<TaskSpec>& specs, const std::function<void(size_t)>& done) {
  Layout layout;
  for (const TaskSpec& t : specs) {
    layout.first_slot.push_back(layout.slots());
    layout.key.resize(layout.slots() + static_cast<size_t>(t.count), {t.q.phase, t.q.opponents});
  }
  auto batch = std::make_shared<Batch>();
  batch->results.resize(layout.slots());
  const Versions versions = NameVersions(specs);
  Restored restored = Restore(specs);
  std::vector<bool> from_store(layout.slots(), false);
  for (size_t t = 0; t < specs.size(); ++t) {
    if (!restored[t]) continue;
    for (int j = 0; j < specs[t].count; ++j) from_store[layout.first_slot[t] + j] = true;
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
    tasks = Enqueue(specs, versions, restored, layout, batch);
    c_->WakeLeasers();
  }
  MURAL_RETURN_IF_ERROR(Await(batch, layout, tasks, from_store, done));
  absl::MutexLock lock(&c_->mu_);
  // Every slot is filled and no report writes to the batch any more.
  return std::move(batch->results);
}

// Step 4: each arrival is counted for GetJob's running rates and handed to `done`.
absl::Status Coordinator::RemoteExecutor::Await(const std::shared_ptr<Batch>& batch,
                                                const Layout& layout,
                                                const std::vector<int64_t>& tasks,
                                                const std::vector<bool>& from_store,
                                                const std::function<void(size_t)>& done) {
  size_t consumed = 0;
  while (consumed < layout.slots()) {
    std::vector<size_t> fresh;
    {
      absl::MutexLock lock(&c_->mu_);
      JobLive& live = c_->LiveOf(run_);
      auto progress = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(c_->mu_) {
        return c_->stopping_ || live.failed || live.cancelled || batch->arrivals.size() > consumed;
      };
      c_->mu_.AwaitWithTimeout(absl::Condition(&progress), absl::Seconds(1));
      if (c_->stopping_) return absl::CancelledError("the coordinator is stopping");
      if (live.cancelled) return absl::CancelledError("the job was cancelled");
      if (batch->arrivals.size() == consumed) {
        // Quiet for a second: reclaim lapsed leases, and give up on tasks out of attempts.
        c_->leases_.ExpireLeases(c_->options_.clock->Now());
        c_->WakeLeasers();  // lapsed leases' tasks are queued again
        for (int64_t id : tasks) {
          if (auto f = c_->leases_.failed().find(id); f != c_->leases_.failed().end()) {
            live.failed = true;
            live.failure = f->second;
          }
        }
      }
      if (live.failed) return absl::AbortedError(live.failure);
      fresh.assign(batch->arrivals.begin() + static_cast<std::ptrdiff_t>(consumed),
                   batch->arrivals.end());
      consumed = batch->arrivals.size();
      for (size_t i : fresh) {
        std::pair<int, int>& c = live.by_count[layout.key[i]];
        ++c.first;
        c.second += batch->results[i].success ? 1 : 0;
        if (!from_store[i]) ++live.run_here;
      }
      // A point of the running RL curves per opponent count that got results.
      for (size_t i : fresh) {
        const auto& [phase, k] = layout.key[i];
        if (phase != experiment::Phase::PHASE_RL) continue;
        const std::pair<int, int>& c = live.by_count[layout.key[i]];
        live.rl_curves[k].Add(c.first, c.second);
      }
    }
    if (done) {
      for (size_t i : fresh) done(i);
    }
  }
  return absl::OkStatus();
}

}  // namespace mural::coordinator
