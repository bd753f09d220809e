#include "coordinator/lease_table.h"

#include <sys/random.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <optional>

#include "absl/strings/str_cat.h"
#include "base/log.h"
#include "base/status_macros.h"

namespace mural::coordinator {

uint64_t RandomToken() {
  uint64_t token = 0;
  while (token == 0) {
    char* at = reinterpret_cast<char*>(&token);
    size_t got = 0;
    while (got < sizeof token) {
      const ssize_t n = getrandom(at + got, sizeof token - got, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) std::abort();  // no kernel randomness: no safe tokens either
      got += static_cast<size_t>(n);
    }
  }
  return token;
}

void LeaseTable::Add(int64_t task, bool urgent) {
  auto [it, fresh] = tasks_.try_emplace(task);
  if (!fresh) return;
  it->second.urgent = urgent;
  queues_[urgent].push_back(task);
}

LeaseTable::Lease LeaseTable::Grant(int64_t id, Task& t, const std::string& worker,
                                    absl::Time now) {
  uint64_t token = options_.token_source();
  // Distinct among the task's leases (and never the accepted one's), whatever the source.
  auto taken = [&](uint64_t x) {
    return x == 0 || x == t.accepted.token ||
           std::any_of(t.live.begin(), t.live.end(), [&](const Lease& l) { return l.token == x; });
  };
  while (taken(token)) token = options_.token_source();
  Lease l{id, ++t.attempts, token, now + options_.lease, now, worker};
  Unindex(id, t);
  t.live.push_back(l);
  Index(id, t);
  deadlines_.insert({l.deadline, id, l.token});
  if (options_.counters.granted) options_.counters.granted->Add();
  return l;
}

void LeaseTable::Forget(const Lease& l) { deadlines_.erase({l.deadline, l.task, l.token}); }

void LeaseTable::Unindex(int64_t id, const Task& t) {
  if (t.live.size() == 1) singles_.erase({t.live.front().granted, id});
}

void LeaseTable::Index(int64_t id, const Task& t) {
  if (!t.done && t.live.size() == 1) singles_.insert({t.live.front().granted, id});
}

void LeaseTable::ExpireLeases(absl::Time now) {
  while (!deadlines_.empty() && std::get<0>(*deadlines_.begin()) <= now) {
    const auto [deadline, id, token] = *deadlines_.begin();
    deadlines_.erase(deadlines_.begin());
    auto it = tasks_.find(id);
    if (it == tasks_.end()) continue;
    Task& t = it->second;
    auto lapsed = std::find_if(t.live.begin(), t.live.end(),
                               [&, token = token](const Lease& l) { return l.token == token; });
    if (lapsed != t.live.end()) {
      spdlog::debug("task {}: the lease of attempt {} by {} expired", id, lapsed->attempt,
                    lapsed->worker);
      Unindex(id, t);
      t.live.erase(lapsed);
      Index(id, t);
      if (options_.counters.expired) options_.counters.expired->Add();
    }
    if (t.done || !t.live.empty()) continue;
    Retry(id, t, "leases expired without a result");
  }
}

void LeaseTable::Retry(int64_t id, Task& t, const std::string& why) {
  // Its last lease ended without a result: try again, or give up.
  if (t.attempts >= options_.max_attempts) {
    failed_[id] = absl::StrCat("task ", id, ": ", t.attempts, " ", why);
    if (!t.worker_error.empty())
      absl::StrAppend(&failed_[id], "; the last worker said: ", t.worker_error);
  } else {
    queues_[t.urgent].push_back(id);
  }
}

absl::Status LeaseTable::Fail(const LeaseClaim& claim, const std::string& reason) {
  MURAL_ASSIGN_OR_RETURN(Task* const task, EndLease(claim));
  Task& t = *task;
  t.worker_error = absl::StrCat(claim.worker, ": ", reason);
  if (t.live.empty() && !t.done) Retry(claim.task, t, "attempts ended without a result");
  return absl::OkStatus();
}

std::vector<LeaseTable::Lease> LeaseTable::Acquire(const std::string& worker, int n, absl::Time now,
                                                   int max_urgent,
                                                   const std::function<bool(int64_t)>& may_take) {
  ExpireLeases(now);
  std::vector<Lease> out;
  int urgent = 0;
  // The first task of the queue this worker may take: dropped, done, failed or leased ones
  // met on the way leave the queue, as they always did; ones it may not take stay.
  auto take_from = [&](std::deque<int64_t>& queue) -> std::optional<int64_t> {
    for (auto it = queue.begin(); it != queue.end();) {
      auto t = tasks_.find(*it);
      if (t == tasks_.end() || t->second.done || failed_.count(*it) || !t->second.live.empty()) {
        it = queue.erase(it);
        continue;
      }
      if (may_take && !may_take(*it)) {
        ++it;
        continue;
      }
      const int64_t id = *it;
      queue.erase(it);
      return id;
    }
    return std::nullopt;
  };
  while (static_cast<int>(out.size()) < n) {
    std::optional<int64_t> id;
    bool was_urgent = false;
    if (urgent < max_urgent) {
      id = take_from(queues_[1]);
      was_urgent = id.has_value();
    }
    if (!id) id = take_from(queues_[0]);
    if (!id) break;
    out.push_back(Grant(*id, tasks_.at(*id), worker, now));
    urgent += was_urgent;
  }
  // Stragglers: a second lease of a task another worker has held for long, oldest first.
  // Only the tasks held long enough are looked at, not every lease out.
  std::vector<int64_t> stragglers;
  for (const auto& [granted, id] : singles_) {
    if (static_cast<int>(out.size() + stragglers.size()) >= n) break;
    if (now - granted < options_.straggler_after) break;
    const Task& t = tasks_.at(id);
    if (t.live.front().worker == worker || failed_.count(id)) continue;
    if (may_take && !may_take(id)) continue;
    if (t.attempts >= options_.max_attempts) continue;
    stragglers.push_back(id);
  }
  for (int64_t id : stragglers) out.push_back(Grant(id, tasks_.at(id), worker, now));
  return out;
}

absl::StatusOr<std::vector<LeaseTable::Lease>::iterator> LeaseTable::Find(const LeaseClaim& c) {
  auto it = tasks_.find(c.task);
  if (it == tasks_.end()) return absl::NotFoundError(absl::StrCat("no task ", c.task));
  std::vector<Lease>& live = it->second.live;
  auto l = std::find_if(live.begin(), live.end(), [&](const Lease& l) {
    return l.token == c.token && l.attempt == c.attempt && l.worker == c.worker;
  });
  if (l == live.end()) {
    // The same words whatever did not match: a caller learns nothing about others' leases.
    return absl::FailedPreconditionError(
        absl::StrCat("task ", c.task, " attempt ", c.attempt, ": no live lease of this worker"));
  }
  return l;
}

absl::Status LeaseTable::Renew(const LeaseClaim& claim, absl::Time now) {
  ExpireLeases(now);
  MURAL_ASSIGN_OR_RETURN(const std::vector<Lease>::iterator l, Find(claim));
  Lease& lease = *l;
  Forget(lease);
  lease.deadline = now + options_.lease;
  deadlines_.insert({lease.deadline, lease.task, lease.token});
  if (options_.counters.renewed) options_.counters.renewed->Add();
  return absl::OkStatus();
}

absl::StatusOr<LeaseTable::Task*> LeaseTable::EndLease(const LeaseClaim& claim) {
  MURAL_ASSIGN_OR_RETURN(const std::vector<Lease>::iterator l, Find(claim));
  Task& t = tasks_.at(claim.task);
  Forget(*l);
  Unindex(claim.task, t);
  t.live.erase(l);
  Index(claim.task, t);
  return &t;
}

absl::Status LeaseTable::GiveBack(const LeaseClaim& claim, bool to_front) {
  MURAL_ASSIGN_OR_RETURN(Task* const task, EndLease(claim));
  Task& t = *task;
  --t.attempts;  // given back, not failed
  if (t.live.empty() && !t.done) {
    if (to_front) {
      queues_[t.urgent].push_front(claim.task);
    } else {
      queues_[t.urgent].push_back(claim.task);
    }
  }
  return absl::OkStatus();
}

absl::Status LeaseTable::Release(const LeaseClaim& claim) { return GiveBack(claim, true); }

absl::Status LeaseTable::Revoke(const LeaseClaim& claim) { return GiveBack(claim, false); }

absl::Status LeaseTable::Check(const LeaseClaim& claim, absl::Time now) {
  ExpireLeases(now);
  auto it = tasks_.find(claim.task);
  if (it != tasks_.end() && it->second.done) {
    const LeaseClaim& a = it->second.accepted;
    if (a.token == claim.token && a.attempt == claim.attempt && a.worker == claim.worker) {
      return absl::OkStatus();
    }
    return absl::FailedPreconditionError(
        absl::StrCat("task ", claim.task, ": already completed under another lease"));
  }
  absl::StatusOr<std::vector<Lease>::iterator> l = Find(claim);
  return l.ok() ? absl::OkStatus() : l.status();
}

absl::StatusOr<LeaseTable::Accepted> LeaseTable::Complete(const LeaseClaim& claim, absl::Time now) {
  MURAL_RETURN_IF_ERROR(Check(claim, now));
  Task& t = tasks_.at(claim.task);
  if (t.done) return Accepted::kRepeat;  // Check: the accepted claim itself
  Unindex(claim.task, t);
  t.done = true;
  t.accepted = claim;
  for (const Lease& l : t.live) Forget(l);
  t.live.clear();  // a straggler's twin is now stale
  ++done_count_;
  return Accepted::kFirst;
}

void LeaseTable::Drop(int64_t task) {
  auto it = tasks_.find(task);
  if (it == tasks_.end()) return;
  if (it->second.done) --done_count_;
  for (const Lease& l : it->second.live) Forget(l);
  Unindex(task, it->second);
  tasks_.erase(it);
  failed_.erase(task);
}

bool LeaseTable::done(int64_t task) const {
  auto it = tasks_.find(task);
  return it != tasks_.end() && it->second.done;
}

}  // namespace mural::coordinator
