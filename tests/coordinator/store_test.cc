// The coordinator's SQLite store on a real file: jobs and results (a row per task's run
// of trials) survive a reopen, a repeated result changes nothing, runs are read back per
// trial whatever task size wrote them (and rows of the older per-trial table too), and the
// file passes integrity_check.
#include "coordinator/store.h"

#include <sqlite3.h>

#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "mural/v1/experiment.pb.h"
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

// §6.1 item 2: a refinement round's trials are keyed apart from the pipeline's with the same
// phase, count and index, and read back with their round, by Results and by ResultRun.
TEST(StoreTest, ARefinementRoundsResultsAreTheirOwn) {
  const std::string path = FreshPath("store_test_rounds.db");
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
  ASSERT_THAT(s, IsOk());
  const int64_t job = *(*s)->CreateJob(JobRecord{});
  EXPECT_TRUE(*(*s)->PutResult(job, {kTrain, 1, 0}, "pipeline"));
  EXPECT_TRUE(*(*s)->PutResult(job, {kTrain, 1, 0, 2}, "round 2"));
  EXPECT_FALSE(*(*s)->PutResult(job, {kTrain, 1, 0, 2}, "again"));
  absl::StatusOr<std::map<ResultKey, std::string>> all = (*s)->Results(job);
  ASSERT_THAT(all, IsOk());
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ(all->at({kTrain, 1, 0}), "pipeline");
  EXPECT_EQ(all->at({kTrain, 1, 0, 2}), "round 2");
  EXPECT_THAT(*(*s)->ResultRun(job, kTrain, 2, 1, 0, 1), ::testing::ElementsAre("round 2"));
  EXPECT_THAT(*(*s)->ResultRun(job, kTrain, 0, 1, 0, 1), ::testing::ElementsAre("pipeline"));
  EXPECT_THAT(*(*s)->ResultRun(job, kTrain, 1, 1, 0, 1), ::testing::IsEmpty());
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
  EXPECT_THAT((*s)->PutResults({{id, {kTrain, 1, 7}, 1, "kept?"}, {42, {kTrain, 1, 0}, 1, "x"}}),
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
  ASSERT_EQ(sqlite3_exec(db, "UPDATE jobs SET state = 'paused'; UPDATE result_runs SET phase = 'x'",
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

// Trial i's bytes: a TrialResult of i cycles.
std::string Trial(int i) {
  mural::v1::TrialResult r;
  r.set_cycles(i);
  r.set_success(i % 2 == 0);
  return r.SerializeAsString();
}

// A run of trials first..first+count-1, as the coordinator stores a task's results.
Store::NewResult TrialRun(int64_t job, int first, int count) {
  mural::v1::TrialResults run;
  for (int i = first; i < first + count; ++i) run.add_results()->ParseFromString(Trial(i));
  return {job, {kTrain, 1, first}, count, run.SerializeAsString()};
}

int64_t Rows(const std::string& path, const char* table) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  int64_t n = -1;
  sqlite3_exec(
      db, absl::StrCat("SELECT COUNT(*) FROM ", table).c_str(),
      [](void* out, int, char** v, char**) {
        *static_cast<int64_t*>(out) = std::atoll(v[0]);
        return 0;
      },
      &n, nullptr);
  sqlite3_close(db);
  return n;
}

TEST(StoreTest, ATasksTrialsAreOneRowAndReadBackPerTrial) {
  const std::string path = FreshPath("store_test_runs.db");
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
  ASSERT_THAT(s, IsOk());
  const int64_t job = *(*s)->CreateJob(JobRecord{});
  ASSERT_THAT((*s)->PutResults({TrialRun(job, 0, 64)}), IsOk());
  EXPECT_EQ(Rows(path, "result_runs"), 1);  // 64 trials, one row
  EXPECT_EQ(*(*s)->ResultCount(job), 64);
  absl::StatusOr<std::map<ResultKey, std::string>> all = (*s)->Results(job);
  ASSERT_THAT(all, IsOk());
  ASSERT_EQ(all->size(), 64u);
  EXPECT_EQ(all->at({kTrain, 1, 37}), Trial(37));  // each trial's bytes, as reported
  absl::StatusOr<std::vector<std::string>> run = (*s)->ResultRun(job, kTrain, 0, 1, 10, 3);
  ASSERT_THAT(run, IsOk());
  EXPECT_THAT(*run, ::testing::ElementsAre(Trial(10), Trial(11), Trial(12)));
  // The same task reported again: acknowledged, nothing new stored.
  absl::StatusOr<std::vector<bool>> again = (*s)->PutResults({TrialRun(job, 0, 64)});
  ASSERT_THAT(again, IsOk());
  EXPECT_THAT(*again, ::testing::ElementsAre(false));
  EXPECT_EQ(Rows(path, "result_runs"), 1);
}

// A coordinator restarted with another --task-trials asks for runs that start and end
// elsewhere than the stored ones: every stored trial is found, up to the first gap.
TEST(StoreTest, RunsOfAnotherTaskSizeAreFoundTrialByTrial) {
  const std::string path = FreshPath("store_test_overlap.db");
  int64_t job = 0;
  {
    absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
    ASSERT_THAT(s, IsOk());
    job = *(*s)->CreateJob(JobRecord{});
    ASSERT_THAT((*s)->PutResults({TrialRun(job, 0, 8), TrialRun(job, 8, 8), TrialRun(job, 24, 8)}),
                IsOk());
  }
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);  // nothing cached
  ASSERT_THAT(s, IsOk());
  // Trials 6..11 lie in two runs; 12..19 then 20..23 missing: the run ends at the gap.
  absl::StatusOr<std::vector<std::string>> run = (*s)->ResultRun(job, kTrain, 0, 1, 6, 16);
  ASSERT_THAT(run, IsOk());
  ASSERT_EQ(run->size(), 10u);
  EXPECT_EQ(run->front(), Trial(6));
  EXPECT_EQ(run->back(), Trial(15));
  // Inside a run that starts before the range: 26..29 of the run from 24.
  run = (*s)->ResultRun(job, kTrain, 0, 1, 26, 4);
  ASSERT_THAT(run, IsOk());
  EXPECT_THAT(*run, ::testing::ElementsAre(Trial(26), Trial(27), Trial(28), Trial(29)));
  EXPECT_THAT(*(*s)->ResultRun(job, kTrain, 0, 1, 16, 8), ::testing::IsEmpty());
  // A longer run stored later is looked for from far enough back.
  ASSERT_THAT((*s)->PutResults({TrialRun(job, 100, 64)}), IsOk());
  EXPECT_EQ((*s)->ResultRun(job, kTrain, 0, 1, 160, 4)->size(), 4u);
  EXPECT_EQ(*(*s)->ResultCount(job), 88);
}

// A file of an older coordinator holds one trial per row in `results`: read as runs of one,
// next to runs.
TEST(StoreTest, PerTrialRowsOfAnOlderFileAreRead) {
  const std::string path = FreshPath("store_test_legacy.db");
  int64_t job = 0;
  {
    absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
    ASSERT_THAT(s, IsOk());
    job = *(*s)->CreateJob(JobRecord{});
    ASSERT_THAT((*s)->PutResults({TrialRun(job, 2, 2)}), IsOk());
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  for (int i : {0, 1}) {
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db,
                                 "INSERT INTO results(job, phase, opponents, idx, result) "
                                 "VALUES(?, 'train', 1, ?, ?)",
                                 -1, &st, nullptr),
              SQLITE_OK);
    const std::string bytes = Trial(i);
    sqlite3_bind_int64(st, 1, job);
    sqlite3_bind_int(st, 2, i);
    sqlite3_bind_blob(st, 3, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(st), SQLITE_DONE) << sqlite3_errmsg(db);
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
  ASSERT_THAT(s, IsOk());
  EXPECT_THAT(*(*s)->ResultRun(job, kTrain, 0, 1, 0, 4),
              ::testing::ElementsAre(Trial(0), Trial(1), Trial(2), Trial(3)));
  EXPECT_EQ(*(*s)->ResultCount(job), 4);
  EXPECT_EQ((*s)->Results(job)->size(), 4u);
}

TEST(StoreTest, ARunThatDoesNotHoldItsTrialsIsDataLoss) {
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(FreshPath("store_test_badrun.db"));
  ASSERT_THAT(s, IsOk());
  const int64_t job = *(*s)->CreateJob(JobRecord{});
  Store::NewResult short_run = TrialRun(job, 0, 2);
  short_run.count = 3;  // says three, holds two
  ASSERT_THAT((*s)->PutResults({short_run}), IsOk());
  EXPECT_THAT((*s)->Results(job),
              StatusIs(absl::StatusCode::kDataLoss, HasSubstr("does not hold them")));
  ASSERT_THAT((*s)->PutResults({{job,
                                 {kTrain, 2, 0},
                                 1,
                                 std::string("\x0a\x05"
                                             "ab")}}),
              IsOk());  // cut short
  EXPECT_THAT((*s)->ResultRun(job, kTrain, 0, 2, 0, 1), StatusIs(absl::StatusCode::kDataLoss));
}

// --backup's copy: taken while the store is open and written, whole, with every job and
// trial; never over an existing file; a file that is not a coordinator's is refused.
TEST(StoreTest, ABackupOfALiveStoreHoldsEverythingAndOverwritesNothing) {
  const std::string path = FreshPath("store_test_live.db");
  const std::string copy = FreshPath("store_test_live.backup.db");
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(path);
  ASSERT_THAT(s, IsOk());
  const int64_t job = *(*s)->CreateJob(JobRecord{});
  ASSERT_THAT((*s)->PutResults({TrialRun(job, 0, 64), TrialRun(job, 64, 8)}), IsOk());
  absl::StatusOr<Store::BackupSummary> b = Store::Backup(path, copy);
  ASSERT_THAT(b, IsOk());
  EXPECT_EQ(b->jobs, 1);
  EXPECT_EQ(b->trials, 72);
  EXPECT_FALSE(std::filesystem::exists(copy + ".partial"));
  ASSERT_THAT((*s)->PutResults({TrialRun(job, 72, 8)}), IsOk());  // the original goes on
  {
    absl::StatusOr<std::unique_ptr<Store>> c = Store::Open(copy);
    ASSERT_THAT(c, IsOk());
    EXPECT_EQ(*(*c)->ResultCount(job), 72);  // the snapshot, not what came after
    EXPECT_EQ((*c)->Results(job)->at({kTrain, 1, 70}), Trial(70));
  }
  const auto size = std::filesystem::file_size(copy);
  EXPECT_THAT(Store::Backup(path, copy),
              StatusIs(absl::StatusCode::kAlreadyExists, HasSubstr("exists: give a new file")));
  EXPECT_EQ(std::filesystem::file_size(copy), size);
  const std::string text = FreshPath("store_test_not_a_db.txt");
  { std::ofstream(text) << "not a database\n"; }
  const std::string nowhere = FreshPath("store_test_nowhere.db");
  EXPECT_FALSE(Store::Backup(text, nowhere).ok());
  EXPECT_FALSE(std::filesystem::exists(nowhere));
  sqlite3* empty = nullptr;  // SQLite, but not a coordinator's
  const std::string other = FreshPath("store_test_other.db");
  ASSERT_EQ(sqlite3_open(other.c_str(), &empty), SQLITE_OK);
  sqlite3_exec(empty, "CREATE TABLE t(x)", nullptr, nullptr, nullptr);
  sqlite3_close(empty);
  EXPECT_THAT(Store::Backup(other, nowhere),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("not a coordinator's")));
  EXPECT_FALSE(std::filesystem::exists(nowhere));
}

}  // namespace
}  // namespace mural::coordinator
