// The coordinator's SQLite store on a real file: jobs and per-trial results survive a
// reopen, a repeated result changes nothing, and the file passes integrity_check.
#include "coordinator/store.h"

#include <sqlite3.h>

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::coordinator {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr experiment::Phase kTrain = experiment::Phase::PHASE_TRAIN;

std::string FreshPath(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/" + name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

TEST(StoreTest, JobsAndResultsSurviveAReopen) {
  const std::string path = FreshPath("store_test_reopen.db");
  int64_t job = 0;
  {
    absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
    ASSERT_THAT(s, IsOk());
    JobRecord record;
    record.spec = "name: \"x\"";
    record.plan = "(plan X)";
    record.scale = 0.5;
    absl::StatusOr<int64_t> id = (*s)->CreateJob(record);
    ASSERT_THAT(id, IsOk());
    job = *id;
    ASSERT_TRUE((*s)->SetJobState(job, experiment::JobState::JOB_STATE_TRAINING).ok());
    EXPECT_TRUE(*(*s)->PutResult(job, {kTrain, 1, 0}, std::string("a\0b", 3)));
    EXPECT_TRUE(*(*s)->PutResult(job, {kTrain, 1, 1}, "second"));
    // A repeated report: acknowledged, the first result stays.
    EXPECT_FALSE(*(*s)->PutResult(job, {kTrain, 1, 0}, "other"));
  }
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
  ASSERT_TRUE(s.ok());
  absl::StatusOr<JobRecord> j = (*s)->GetJob(job);
  ASSERT_TRUE(j.ok());
  EXPECT_EQ(j->state, experiment::JobState::JOB_STATE_TRAINING);
  EXPECT_EQ(j->spec, "name: \"x\"");
  EXPECT_EQ(j->scale, 0.5);
  EXPECT_GT(j->created_unix, 0);
  absl::StatusOr<std::map<ResultKey, std::string>> r = (*s)->Results(job);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r->at({kTrain, 1, 0}), std::string("a\0b", 3));  // bytes, not text
  EXPECT_EQ(*(*s)->IntegrityCheck(), "ok");
  EXPECT_EQ((*s)->ListJobs()->size(), 1u);
}

TEST(StoreTest, UnknownJobsAndBadPaths) {
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(FreshPath("store_test_unknown.db"));
  ASSERT_TRUE(s.ok());
  EXPECT_THAT((*s)->GetJob(42), StatusIs(absl::StatusCode::kNotFound, "no job 42"));
  EXPECT_THAT((*s)->SetJobState(42, experiment::JobState::JOB_STATE_DONE),
              StatusIs(absl::StatusCode::kNotFound, "no job 42"));
  // A result for a job that does not exist breaks the foreign key: NOT_FOUND, as for
  // SetJobState, and nothing of its batch is stored.
  EXPECT_THAT((*s)->PutResult(42, {kTrain, 1, 0}, "x"),
              StatusIs(absl::StatusCode::kNotFound, "no job 42"));
  const int64_t id = *(*s)->CreateJob(JobRecord{});
  EXPECT_THAT((*s)->PutResults({{id, {kTrain, 1, 7}, "kept?"}, {42, {kTrain, 1, 0}, "x"}}),
              StatusIs(absl::StatusCode::kNotFound, "no job 42"));
  EXPECT_EQ((*s)->Results(id)->count({kTrain, 1, 7}), 0u);
  // The system's reason gives the code: no such directory (ENOENT), a directory (EISDIR).
  EXPECT_THAT(Store::Open("/nonexistent-dir/x/store.db"),
              StatusIs(absl::StatusCode::kNotFound, StartsWith("/nonexistent-dir/x/store.db: ")));
}

// States and phases are stored by name (readable in the sqlite3 shell): a name this build
// does not know (a newer coordinator's, or a hand edit) is DATA_LOSS, not a guess.
TEST(StoreTest, AStateOrPhaseNameItDoesNotKnowIsDataLoss) {
  const std::string path = FreshPath("store_test_names.db");
  int64_t job = 0;
  {
    absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
    ASSERT_TRUE(s.ok());
    job = *(*s)->CreateJob(JobRecord{});
    ASSERT_TRUE(*(*s)->PutResult(job, {kTrain, 1, 0}, "x"));
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE jobs SET state = 'paused'; UPDATE results SET phase = 'x'",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
  ASSERT_TRUE(s.ok());
  const std::string unknown_state =
      absl::StrCat("job ", job, " has the unknown state \"paused\" in the store");
  EXPECT_THAT((*s)->GetJob(job), StatusIs(absl::StatusCode::kDataLoss, unknown_state));
  EXPECT_THAT((*s)->ListJobs(), StatusIs(absl::StatusCode::kDataLoss, unknown_state));
  EXPECT_THAT((*s)->Results(job),
              StatusIs(absl::StatusCode::kDataLoss,
                       absl::StrCat("job ", job, " has a result of the unknown phase \"x\"")));
}

}  // namespace
}  // namespace mural::coordinator
