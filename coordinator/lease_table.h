// The tasks of a job and their leases (DESIGN §4.6): a worker leases queued tasks; a lease
// has a deadline, an attempt number and a fencing token; renewals extend it; an expired lease
// puts the task back in the queue with the next attempt; a report whose token is not a live
// lease of the task is rejected; a repeated report of an accepted attempt is acknowledged and
// ignored; a task whose attempts run out fails (no endless retries). Near the end, when the
// queue is empty, a task leased long enough ago may be leased a second time (a straggler);
// the first accepted report wins.
//
// A lease belongs to the worker it was granted to: renewing, releasing or completing it
// takes the task, attempt, token and worker together (a LeaseClaim), and tokens are random
// 64-bit numbers, so a report cannot be guessed, nor land on another process's task.
//
//   LeaseTable t({.lease = absl::Seconds(30), .max_attempts = 5});
//   t.Add(7);
//   std::vector<LeaseTable::Lease> got = t.Acquire("w1", 4, now);
//   t.Renew(got[0].claim(), now + absl::Seconds(10));
//   absl::StatusOr<LeaseTable::Accepted> a = t.Complete(got[0].claim(), now);
//
// Pure and single-threaded: the coordinator holds it under its lock and persists what it
// accepts. Time comes from the caller, so tests need no clock.
#ifndef MURAL_COORDINATOR_LEASE_TABLE_H_
#define MURAL_COORDINATOR_LEASE_TABLE_H_

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "base/metrics.h"

namespace mural::coordinator {

// What a worker quotes for a lease it holds: all four must be the lease's.
struct LeaseClaim {
  int64_t task = 0;
  int attempt = 0;
  uint64_t token = 0;
  std::string worker;
};

// 64 bits from the kernel's CSPRNG (getrandom), never 0: a lease token no one can guess.
uint64_t RandomToken();

class LeaseTable {
 public:
  struct Options {
    absl::Duration lease = absl::Seconds(30);
    int max_attempts = 5;
    // With the queue empty, a task leased at least this long ago may be leased again.
    absl::Duration straggler_after = absl::Seconds(60);
    // Where tokens come from (tests may count instead).
    std::function<uint64_t()> token_source = RandomToken;
    // Counted where given (the coordinator's metrics, coordinator/metrics.h).
    struct Counters {
      metrics::Counter* granted = nullptr;
      metrics::Counter* renewed = nullptr;
      metrics::Counter* expired = nullptr;
    };
    Counters counters = {};
  };

  struct Lease {
    int64_t task = 0;
    int attempt = 0;     // 1 for the first lease of the task
    uint64_t token = 0;  // random, distinct among the task's leases
    absl::Time deadline;
    absl::Time granted;
    std::string worker;
    LeaseClaim claim() const { return {task, attempt, token, worker}; }
  };

  enum class Accepted { kFirst, kRepeat };  // kRepeat: already accepted, ignore the result

  explicit LeaseTable(Options options) : options_(std::move(options)) {}

  // Queues a task (ids unique; a known id is ignored). Urgent tasks are leased before all
  // others: a chain of RL rounds waits on each of its trials, while retrieval and search
  // trials only fill the time.
  void Add(int64_t task, bool urgent = false);

  // Up to `n` leases for `worker`: queued tasks first (urgent ones, then the others; each in
  // the order added, re-queued ones after them), then stragglers. Expired leases are
  // reclaimed first.
  // At most `max_urgent` of them urgent (a worker runs its leases one after the other, so
  // two urgent tasks in one lease would wait on each other).
  // `may_take`, when given, says which tasks this worker may have (the coordinator: those
  // of jobs its backend runs); the others stay queued, in their order.
  std::vector<Lease> Acquire(const std::string& worker, int n, absl::Time now,
                             int max_urgent = 1 << 30,
                             const std::function<bool(int64_t task)>& may_take = nullptr);

  // Extends a live lease to now + lease. FAILED_PRECONDITION when the claim is not a live
  // lease of the task (expired, released, superseded, the task is done, or another worker,
  // attempt or token): the worker must abort it. NOT_FOUND for an unknown task.
  absl::Status Renew(const LeaseClaim& claim, absl::Time now);

  // A worker gives a lease back (draining): the task is queued again at the front, same
  // attempt count.
  absl::Status Release(const LeaseClaim& claim);

  // A worker could not run its lease's task (its server did not answer, a plan it could not
  // parse): the lease ends and counts as a failed attempt. The task is queued again at the
  // back, or fails once max_attempts are used up, and its failure then quotes the last
  // worker's reason (also when a later lease expires instead).
  absl::Status Fail(const LeaseClaim& claim, const std::string& reason);

  // A lease whose result was refused (it does not fit its task): the lease ends and the task
  // is queued again at the back, the attempt not counted, so one bad worker cannot use up a
  // task's attempts and fail its job.
  absl::Status Revoke(const LeaseClaim& claim);

  // Whether the claim is a live lease of its task (OK), or why not, as Complete would say.
  absl::Status Check(const LeaseClaim& claim, absl::Time now);

  // A result for a lease. kFirst: accept it (the caller stores it); kRepeat: the same claim
  // was accepted before. FAILED_PRECONDITION for a claim that holds no live lease (a late
  // report after expiry, another lease's result was accepted first, another worker's).
  absl::StatusOr<Accepted> Complete(const LeaseClaim& claim, absl::Time now);

  // Reclaims expired leases: the task is queued again with the next attempt, or fails once
  // max_attempts leases have expired.
  void ExpireLeases(absl::Time now);

  // Forgets a task (its job was cancelled): it is never leased again, and its leases'
  // renewals and reports get NOT_FOUND.
  void Drop(int64_t task);

  bool done(int64_t task) const;
  // Tasks that ran out of attempts, with the reason.
  const std::map<int64_t, std::string>& failed() const { return failed_; }
  size_t queued() const { return queues_[0].size() + queues_[1].size(); }
  size_t remaining() const { return tasks_.size() - done_count_ - failed_.size(); }

 private:
  struct Task {
    int attempts = 0;  // leases handed out that counted as attempts
    bool urgent = false;
    bool done = false;
    LeaseClaim accepted;
    std::vector<Lease> live;   // usually one; two for a straggler
    std::string worker_error;  // the last worker's reason for not running it (Fail)
  };
  // Queues a task whose last lease ended again, or fails it when its attempts are used up.
  void Retry(int64_t id, Task& t, const std::string& why);
  Lease Grant(int64_t id, Task& t, const std::string& worker, absl::Time now);
  // The live lease the claim names, or why there is none.
  absl::StatusOr<std::vector<Lease>::iterator> Find(const LeaseClaim& c);
  absl::Status GiveBack(const LeaseClaim& claim, bool to_front);
  // Ends the live lease the claim names (Release, Revoke, Fail); its task, or why not.
  absl::StatusOr<Task*> EndLease(const LeaseClaim& claim);

  void Forget(const Lease& l);  // out of deadlines_
  // singles_ follows a task's live leases: Unindex before they change, Index after.
  void Unindex(int64_t id, const Task& t);
  void Index(int64_t id, const Task& t);

  Options options_;
  std::map<int64_t, Task> tasks_;
  // Every live lease by deadline, so expiry costs the leases that lapsed, not the table.
  std::set<std::tuple<absl::Time, int64_t, uint64_t>> deadlines_;
  // The straggler candidates: tasks not done with one live lease, by when it was granted.
  std::set<std::pair<absl::Time, int64_t>> singles_;
  std::array<std::deque<int64_t>, 2> queues_;  // [1]: urgent
  size_t done_count_ = 0;
  std::map<int64_t, std::string> failed_;
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_LEASE_TABLE_H_
