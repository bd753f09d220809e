#include "coordinator/lease_table.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace mural::coordinator {

void LeaseTable::Add(int64_t task, bool urgent) {
  auto [it, fresh] = tasks_.try_emplace(task);
  if (!fresh) return;
  it->second.urgent = urgent;
  queues_[urgent].push_back(task);
}

LeaseTable::Lease LeaseTable::Grant(int64_t id, Task& t, const std::string& worker,
                                    absl::Time now) {
  Lease l{id, ++t.attempts, next_token_++, now + options_.lease, now, worker};
  t.live.push_back(l);
  deadlines_.insert({l.deadline, id, l.token});
  held_.insert(id);
  return l;
}

void LeaseTable::Forget(const Lease& l) { deadlines_.erase({l.deadline, l.task, l.token}); }

void LeaseTable::ExpireLeases(absl::Time now) {
  while (!deadlines_.empty() && std::get<0>(*deadlines_.begin()) <= now) {
    const auto [deadline, id, token] = *deadlines_.begin();
    deadlines_.erase(deadlines_.begin());
    auto it = tasks_.find(id);
    if (it == tasks_.end()) continue;
    Task& t = it->second;
    std::erase_if(t.live, [&, token = token](const Lease& l) { return l.token == token; });
    if (t.done || !t.live.empty()) continue;
    held_.erase(id);
    // Its last lease lapsed: try again, or give up.
    if (t.attempts >= options_.max_attempts) {
      failed_[id] = absl::StrCat("task ", id, ": ", t.attempts, " leases expired without a result");
    } else {
      queues_[t.urgent].push_back(id);
    }
  }
}

std::vector<LeaseTable::Lease> LeaseTable::Acquire(const std::string& worker, int n, absl::Time now,
                                                   int max_urgent) {
  ExpireLeases(now);
  std::vector<Lease> out;
  int urgent = 0;
  while (static_cast<int>(out.size()) < n) {
    const bool take_urgent = !queues_[1].empty() && urgent < max_urgent;
    if (!take_urgent && queues_[0].empty()) break;
    std::deque<int64_t>& queue = take_urgent ? queues_[1] : queues_[0];
    const int64_t id = queue.front();
    queue.pop_front();
    auto it = tasks_.find(id);
    if (it == tasks_.end()) continue;  // dropped
    Task& t = it->second;
    if (t.done || failed_.count(id) || !t.live.empty()) continue;
    out.push_back(Grant(id, t, worker, now));
    urgent += take_urgent;
  }
  // Stragglers: a second lease of a task another worker has held for long.
  for (int64_t id : held_) {
    if (static_cast<int>(out.size()) >= n) break;
    Task& t = tasks_.at(id);
    if (t.done || t.live.size() != 1 || failed_.count(id)) continue;
    const Lease& held = t.live.front();
    if (held.worker == worker || now - held.granted < options_.straggler_after) continue;
    if (t.attempts >= options_.max_attempts) continue;
    out.push_back(Grant(id, t, worker, now));
  }
  return out;
}

absl::Status LeaseTable::Renew(int64_t task, uint64_t token, absl::Time now) {
  ExpireLeases(now);
  auto it = tasks_.find(task);
  if (it == tasks_.end()) return absl::NotFoundError(absl::StrCat("no task ", task));
  for (Lease& l : it->second.live) {
    if (l.token == token) {
      Forget(l);
      l.deadline = now + options_.lease;
      deadlines_.insert({l.deadline, task, token});
      return absl::OkStatus();
    }
  }
  return absl::FailedPreconditionError(
      absl::StrCat("task ", task, ": token ", token, " holds no live lease"));
}

absl::Status LeaseTable::Release(int64_t task, uint64_t token) {
  auto it = tasks_.find(task);
  if (it == tasks_.end()) return absl::NotFoundError(absl::StrCat("no task ", task));
  Task& t = it->second;
  const size_t before = t.live.size();
  std::erase_if(t.live, [&](const Lease& l) {
    if (l.token != token) return false;
    Forget(l);
    return true;
  });
  if (t.live.size() == before) {
    return absl::FailedPreconditionError(
        absl::StrCat("task ", task, ": token ", token, " holds no live lease"));
  }
  --t.attempts;  // given back, not failed
  if (t.live.empty()) held_.erase(task);
  if (t.live.empty() && !t.done) queues_[t.urgent].push_front(task);
  return absl::OkStatus();
}

absl::StatusOr<LeaseTable::Accepted> LeaseTable::Complete(int64_t task, uint64_t token,
                                                          absl::Time now) {
  ExpireLeases(now);
  auto it = tasks_.find(task);
  if (it == tasks_.end()) return absl::NotFoundError(absl::StrCat("no task ", task));
  Task& t = it->second;
  if (t.done) {
    if (t.accepted_token == token) return Accepted::kRepeat;
    return absl::FailedPreconditionError(
        absl::StrCat("task ", task, ": already completed under another lease"));
  }
  const bool live =
      std::any_of(t.live.begin(), t.live.end(), [&](const Lease& l) { return l.token == token; });
  if (!live) {
    return absl::FailedPreconditionError(
        absl::StrCat("task ", task, ": token ", token, " holds no live lease"));
  }
  t.done = true;
  t.accepted_token = token;
  for (const Lease& l : t.live) Forget(l);
  t.live.clear();  // a straggler's twin is now stale
  held_.erase(task);
  ++done_count_;
  return Accepted::kFirst;
}

void LeaseTable::Drop(int64_t task) {
  auto it = tasks_.find(task);
  if (it == tasks_.end()) return;
  if (it->second.done) --done_count_;
  for (const Lease& l : it->second.live) Forget(l);
  held_.erase(task);
  tasks_.erase(it);
  failed_.erase(task);
}

bool LeaseTable::done(int64_t task) const {
  auto it = tasks_.find(task);
  return it != tasks_.end() && it->second.done;
}

}  // namespace mural::coordinator
