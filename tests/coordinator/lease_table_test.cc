// The lease state machine: deadlines, attempts, fencing tokens, idempotent reports,
// re-queue limits and stragglers, with time supplied by the test.
#include "coordinator/lease_table.h"

#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::coordinator {
namespace {

using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

// The two ways a claim is refused (FAILED_PRECONDITION), told apart by their words.
auto NoLiveLease() {
  return StatusIs(absl::StatusCode::kFailedPrecondition,
                  HasSubstr(": no live lease of this worker"));
}
auto CompletedUnderAnotherLease() {
  return StatusIs(absl::StatusCode::kFailedPrecondition,
                  HasSubstr(": already completed under another lease"));
}

const absl::Time t0 = absl::FromUnixSeconds(1000);
absl::Time At(int seconds) { return t0 + absl::Seconds(seconds); }

LeaseTable::Options Opts(int max_attempts = 3) {
  return {.lease = absl::Seconds(30),
          .max_attempts = max_attempts,
          .straggler_after = absl::Seconds(60)};
}

TEST(LeaseTableTest, LeasesQueuedTasksInOrderWithUniqueTokens) {
  LeaseTable t(Opts());
  for (int id : {5, 3, 9}) t.Add(id);
  t.Add(3);  // known: ignored
  const std::vector<LeaseTable::Lease> a = t.Acquire("w1", 2, At(0));
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].task, 5);
  EXPECT_EQ(a[1].task, 3);
  EXPECT_EQ(a[0].attempt, 1);
  EXPECT_EQ(a[0].deadline, At(30));
  const std::vector<LeaseTable::Lease> b = t.Acquire("w2", 5, At(1));
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].task, 9);
  std::set<uint64_t> tokens = {a[0].token, a[1].token, b[0].token};
  EXPECT_EQ(tokens.size(), 3u);
  EXPECT_TRUE(t.Acquire("w3", 5, At(2)).empty());  // nothing queued, no straggler yet
  EXPECT_EQ(t.remaining(), 3u);
}

// A worker may be kept from some tasks (another backend's job): it gets the others, in
// order, urgent first, and the tasks it may not take stay queued in their order for the
// next worker; they are no stragglers of it either.
TEST(LeaseTableTest, TasksAWorkerMayNotTakeStayQueuedInOrder) {
  LeaseTable t(Opts());
  for (int id : {1, 2, 3, 4}) t.Add(id);
  t.Add(7, /*urgent=*/true);
  auto odd = [](int64_t task) { return task % 2 == 1; };
  const std::vector<LeaseTable::Lease> a = t.Acquire("w1", 5, At(0), 1 << 30, odd);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].task, 7);
  EXPECT_EQ(a[1].task, 1);
  EXPECT_EQ(a[2].task, 3);
  EXPECT_EQ(t.queued(), 2u);
  EXPECT_TRUE(t.Acquire("w1", 5, At(1), 1 << 30, odd).empty());
  const std::vector<LeaseTable::Lease> b = t.Acquire("w2", 5, At(2));
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].task, 2);
  EXPECT_EQ(b[1].task, 4);
  // Long held: w3 may take no odd task, so none of the held odd ones is its straggler.
  auto even = [](int64_t task) { return task % 2 == 0; };
  for (const LeaseTable::Lease& l : t.Acquire("w3", 5, At(100), 1 << 30, even)) {
    EXPECT_EQ(l.task % 2, 0) << l.task;
  }
}

TEST(LeaseTableTest, UrgentTasksAreLeasedFirstAndStayUrgentWhenRequeued) {
  LeaseTable t(Opts());
  for (int id : {1, 2, 3}) t.Add(id);  // retrieval/search: fill the time
  t.Add(10, /*urgent=*/true);          // an RL chain's trials: leased first
  t.Add(11, /*urgent=*/true);
  EXPECT_EQ(t.queued(), 5u);
  std::vector<LeaseTable::Lease> a = t.Acquire("w1", 3, At(0));
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].task, 10);
  EXPECT_EQ(a[1].task, 11);
  EXPECT_EQ(a[2].task, 1);
  // 10's lease lapses: it comes back ahead of the plain tasks still queued.
  EXPECT_TRUE(t.Renew(a[1].claim(), At(20)).ok());
  EXPECT_TRUE(t.Renew(a[2].claim(), At(20)).ok());
  std::vector<LeaseTable::Lease> b = t.Acquire("w2", 2, At(31));
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].task, 10);
  EXPECT_EQ(b[0].attempt, 2);
  EXPECT_EQ(b[1].task, 2);
  // Released urgent work goes back to the front of its queue, too.
  EXPECT_TRUE(t.Release(b[0].claim()).ok());
  t.Add(12, /*urgent=*/true);
  // At most one urgent task in a lease when asked: the rest of it is plain work.
  std::vector<LeaseTable::Lease> c = t.Acquire("w3", 3, At(32), /*max_urgent=*/1);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].task, 10);
  EXPECT_EQ(c[1].task, 3);
  std::vector<LeaseTable::Lease> d = t.Acquire("w4", 3, At(33));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].task, 12);
}

TEST(LeaseTableTest, RenewalsKeepALeaseAliveAndExpiryRequeuesWithTheNextAttempt) {
  LeaseTable t(Opts());
  t.Add(1);
  const LeaseTable::Lease first = t.Acquire("w1", 1, At(0))[0];
  EXPECT_TRUE(t.Renew(first.claim(), At(25)).ok());  // deadline now 55
  EXPECT_TRUE(t.Acquire("w2", 1, At(50)).empty());
  // Past the deadline: the lease is gone, the task queued again as attempt 2.
  EXPECT_THAT(t.Renew(first.claim(), At(56)), NoLiveLease());
  const std::vector<LeaseTable::Lease> again = t.Acquire("w2", 1, At(57));
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].attempt, 2);
  EXPECT_NE(again[0].token, first.token);
  // The late report of the first lease is fenced off; the current one is accepted once.
  EXPECT_THAT(t.Complete(first.claim(), At(58)), NoLiveLease());
  absl::StatusOr<LeaseTable::Accepted> ok = t.Complete(again[0].claim(), At(59));
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, LeaseTable::Accepted::kFirst);
  // Repeated: acknowledged and ignored. The first lease stays rejected.
  EXPECT_EQ(*t.Complete(again[0].claim(), At(60)), LeaseTable::Accepted::kRepeat);
  EXPECT_THAT(t.Complete(first.claim(), At(61)), CompletedUnderAnotherLease());
  EXPECT_TRUE(t.done(1));
  EXPECT_EQ(t.remaining(), 0u);
  EXPECT_THAT(t.Renew(again[0].claim(), At(62)), NoLiveLease());
}

TEST(LeaseTableTest, ATaskFailsWhenItsAttemptsRunOut) {
  LeaseTable t(Opts(/*max_attempts=*/3));
  t.Add(4);
  int clock = 0;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    const std::vector<LeaseTable::Lease> l = t.Acquire("w", 1, At(clock));
    ASSERT_EQ(l.size(), 1u) << attempt;
    EXPECT_EQ(l[0].attempt, attempt);
    clock += 31;  // let it expire
  }
  EXPECT_TRUE(t.Acquire("w", 1, At(clock)).empty());
  ASSERT_EQ(t.failed().count(4), 1u);
  EXPECT_NE(t.failed().at(4).find("3 leases expired"), std::string::npos);
  EXPECT_EQ(t.remaining(), 0u);
}

// A worker that cannot run a task says why: a failed attempt, and the task's failure once
// its attempts are used up names that reason, however the last attempt ended.
TEST(LeaseTableTest, AWorkersFailureSpendsAnAttemptAndIsTheReasonTheTaskFails) {
  LeaseTable t(Opts(/*max_attempts=*/3));
  t.Add(5);
  const LeaseTable::Lease first = t.Acquire("w1", 1, At(0))[0];
  EXPECT_TRUE(t.Fail(first.claim(), "no message from the server").ok());
  EXPECT_THAT(t.Fail(first.claim(), "again"), NoLiveLease());  // once
  const LeaseTable::Lease second = t.Acquire("w2", 1, At(1))[0];
  EXPECT_EQ(second.attempt, 2);
  EXPECT_TRUE(t.Fail(second.claim(), "no message from the server").ok());
  const LeaseTable::Lease third = t.Acquire("w1", 1, At(2))[0];
  EXPECT_EQ(third.attempt, 3);
  EXPECT_TRUE(t.Acquire("w1", 1, At(40)).empty());  // the third lapses
  ASSERT_EQ(t.failed().count(5), 1u);
  EXPECT_EQ(t.failed().at(5),
            "task 5: 3 leases expired without a result; the last worker said: w2: no message "
            "from the server");
  EXPECT_EQ(t.remaining(), 0u);
}

TEST(LeaseTableTest, ReleaseGivesTheTaskBackWithoutSpendingAnAttempt) {
  LeaseTable t(Opts(/*max_attempts=*/1));
  t.Add(8);
  const LeaseTable::Lease l = t.Acquire("w1", 1, At(0))[0];
  EXPECT_TRUE(t.Release(l.claim()).ok());
  EXPECT_THAT(t.Release(l.claim()), NoLiveLease());  // once
  const std::vector<LeaseTable::Lease> again = t.Acquire("w2", 1, At(1));
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].attempt, 1);
  EXPECT_TRUE(t.Complete(again[0].claim(), At(2)).ok());
}

TEST(LeaseTableTest, AStragglerIsLeasedTwiceAndTheFirstReportWins) {
  LeaseTable t(Opts());
  t.Add(2);
  const LeaseTable::Lease slow = t.Acquire("slow", 1, At(0))[0];
  for (int s = 20; s <= 80; s += 20) ASSERT_TRUE(t.Renew(slow.claim(), At(s)).ok());
  EXPECT_TRUE(t.Acquire("slow", 1, At(70)).empty());  // not to the same worker
  const std::vector<LeaseTable::Lease> twin = t.Acquire("fast", 1, At(70));
  ASSERT_EQ(twin.size(), 1u);
  EXPECT_EQ(twin[0].attempt, 2);
  EXPECT_TRUE(t.Complete(twin[0].claim(), At(75)).ok());
  // The slow worker learns it lost the task at its next renewal, and its report is refused.
  EXPECT_THAT(t.Renew(slow.claim(), At(80)), NoLiveLease());
  EXPECT_THAT(t.Complete(slow.claim(), At(81)), CompletedUnderAnotherLease());
}

TEST(LeaseTableTest, UnknownTasksAreNotFound) {
  LeaseTable t(Opts());
  EXPECT_THAT(t.Renew({99, 1, 1, "w1"}, At(0)),
              StatusIs(absl::StatusCode::kNotFound, "no task 99"));
  EXPECT_THAT(t.Complete({99, 1, 1, "w1"}, At(0)),
              StatusIs(absl::StatusCode::kNotFound, "no task 99"));
  EXPECT_THAT(t.Release({99, 1, 1, "w1"}), StatusIs(absl::StatusCode::kNotFound, "no task 99"));
}

TEST(LeaseTableTest, ALeaseIsItsWorkersAndOnlyTheWholeClaimCounts) {
  LeaseTable t(Opts());
  t.Add(6);
  const LeaseTable::Lease l = t.Acquire("w1", 1, At(0))[0];
  LeaseClaim other_worker = l.claim();
  other_worker.worker = "w2";
  LeaseClaim other_attempt = l.claim();
  other_attempt.attempt = 2;
  LeaseClaim other_token = l.claim();
  other_token.token ^= 1;
  for (const LeaseClaim& c : {other_worker, other_attempt, other_token}) {
    EXPECT_THAT(t.Renew(c, At(1)), NoLiveLease());
    EXPECT_THAT(t.Release(c), NoLiveLease());
    EXPECT_THAT(t.Complete(c, At(1)), NoLiveLease());
  }
  EXPECT_EQ(t.queued(), 0u);  // none of them touched the lease
  EXPECT_EQ(*t.Complete(l.claim(), At(2)), LeaseTable::Accepted::kFirst);
  // A repeat is the accepted claim itself, not any claim with its token.
  EXPECT_EQ(*t.Complete(l.claim(), At(3)), LeaseTable::Accepted::kRepeat);
  EXPECT_THAT(t.Complete(other_worker, At(3)), CompletedUnderAnotherLease());
}

TEST(LeaseTableTest, ARevokedLeaseRequeuesTheTaskAtTheBackWithoutSpendingAnAttempt) {
  LeaseTable t(Opts(/*max_attempts=*/1));
  t.Add(1);
  t.Add(2);
  const LeaseTable::Lease bad = t.Acquire("bad", 1, At(0))[0];
  ASSERT_EQ(bad.task, 1);
  EXPECT_TRUE(t.Revoke(bad.claim()).ok());
  EXPECT_THAT(t.Revoke(bad.claim()), NoLiveLease());  // once

  // Behind the task that was waiting, and still on its first attempt: max_attempts = 1 and a
  // bad worker's results do not fail the task.
  const std::vector<LeaseTable::Lease> next = t.Acquire("good", 2, At(1));
  ASSERT_EQ(next.size(), 2u);
  EXPECT_EQ(next[0].task, 2);
  EXPECT_EQ(next[1].task, 1);
  EXPECT_EQ(next[1].attempt, 1);
  EXPECT_TRUE(t.failed().empty());
}

TEST(LeaseTableTest, TokensAreRandomAndDistinctEvenFromABadSource) {
  EXPECT_NE(RandomToken(), RandomToken());  // 2^-64 to fail
  LeaseTable::Options o = Opts();
  o.token_source = [] { return uint64_t{7}; };  // the same every time
  LeaseTable t(o);
  t.Add(1);
  const LeaseTable::Lease first = t.Acquire("a", 1, At(0))[0];
  ASSERT_TRUE(t.Renew(first.claim(), At(0)).ok());
  EXPECT_EQ(first.token, 7u);
  int calls = 0;
  o.token_source = [&calls] { return uint64_t(++calls < 3 ? 7 : 8); };
  LeaseTable u(o);
  u.Add(1);
  const LeaseTable::Lease a = u.Acquire("a", 1, At(0))[0];
  ASSERT_TRUE(u.Renew(a.claim(), At(29)).ok());
  ASSERT_TRUE(u.Renew(a.claim(), At(50)).ok());
  const LeaseTable::Lease b = u.Acquire("b", 1, At(61))[0];  // a straggler twin
  EXPECT_EQ(a.token, 7u);
  EXPECT_EQ(b.token, 8u);  // 7 is taken by the live lease: drawn again
}

}  // namespace
}  // namespace mural::coordinator
