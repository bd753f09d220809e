// The coordinator's metrics hooks (coordinator/metrics.h), in process on a ManualClock:
// each outcome of a report, lease and renewal lands in its counter, with its task's phase
// and opponent count, and the scrape-time values read the coordinator.
#include "coordinator/metrics.h"

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "coordinator/coordinator.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/status_matchers.h"

namespace mural::coordinator {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

mural::v1::TrialResult ResultFor(int agents) {
  mural::v1::TrialResult r;
  for (int i = 0; i < agents; ++i) r.add_agents()->set_role(i == 0 ? "A" : "B");
  return r;
}

LeaseClaim ClaimOf(const mural::v1::Task& t, const std::string& worker) {
  return {t.task(), t.attempt(), t.token(), worker};
}

TEST(CoordinatorMetricsTest, EveryOutcomeIsCountedWithItsTasksPhaseAndOpponents) {
  const std::string db = ::testing::TempDir() + "/coordinator_metrics.db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  absl::StatusOr<std::unique_ptr<Store>> store = Store::Open(db);
  ASSERT_THAT(store, IsOk());
  metrics::Registry registry;
  CoordinatorMetrics m(registry);
  ManualClock clock;
  Coordinator::Options o;
  o.lease = absl::Milliseconds(300);
  o.task_trials = 1;
  o.clock = &clock;
  o.metrics = &m;
  Coordinator c(store->get(), o);
  m.Watch(&c);
  ASSERT_THAT(c.Submit(testing::SinglepassSpec(), testing::SinglepassPlan(), 0.01), IsOk());
  const std::string w = *c.Register("w");
  std::vector<mural::v1::Task> got;
  for (int i = 0; i < 20 && got.size() < 3; ++i) {
    absl::StatusOr<std::vector<mural::v1::Task>> more = c.Lease(w, 3 - got.size());
    ASSERT_THAT(more, IsOk());
    got.insert(got.end(), more->begin(), more->end());
  }
  ASSERT_EQ(got.size(), 3u);
  auto labels = [](const mural::v1::Task& t) {
    return absl::StrCat("{phase=\"train\",opponents=\"", t.opponents(), "\"} 1\n");
  };
  EXPECT_THAT(c.Report(ClaimOf(got[0], w), ResultFor(2)), IsOk());  // accepted
  EXPECT_THAT(c.Report(ClaimOf(got[0], w), ResultFor(2)), IsOk());  // a repeat
  EXPECT_THAT(c.Report(ClaimOf(got[1], w), ResultFor(1)),           // not its shape
              StatusIs(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(c.Renew(ClaimOf(got[2], w)), IsOk());
  clock.Advance(absl::Milliseconds(400));  // got[2]'s lease lapses
  EXPECT_THAT(c.Report(ClaimOf(got[2], w), ResultFor(2)),
              StatusIs(absl::StatusCode::kFailedPrecondition));
  const std::string text = registry.Expose();
  EXPECT_THAT(text, HasSubstr("mural_trials_accepted_total" + labels(got[0])));
  // An accepted task is forgotten: what its repeat was is not known any more.
  EXPECT_THAT(
      text, HasSubstr("mural_trials_repeated_total{phase=\"unknown\",opponents=\"unknown\"} 1\n"));
  EXPECT_THAT(text, HasSubstr("mural_trials_refused_total" + labels(got[1])));
  EXPECT_THAT(text, HasSubstr("mural_trials_stale_total" + labels(got[2])));
  EXPECT_THAT(text, HasSubstr("\nmural_leases_granted_total 3\n"));
  EXPECT_THAT(text, HasSubstr("\nmural_leases_renewed_total 1\n"));
  EXPECT_THAT(text, HasSubstr("\nmural_leases_expired_total 1\n"));
  EXPECT_THAT(text, HasSubstr("\nmural_sqlite_commit_rows_count 1\n"));
  EXPECT_THAT(text, HasSubstr("\nmural_jobs{state=\"training\"} 1\n"));
  EXPECT_THAT(text, HasSubstr("\nmural_jobs{state=\"done\"} 0\n"));
  EXPECT_THAT(text, HasSubstr("\nmural_workers_registered 1\n"));
}

}  // namespace
}  // namespace mural::coordinator
