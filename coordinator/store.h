// The coordinator's durable state: one SQLite file (DESIGN §4.6). WAL journal; every write
// in a BEGIN IMMEDIATE transaction; synchronous=FULL, so a result whose commit returned has
// reached the disk and survives SIGKILL of the coordinator (and power loss).
//
//   absl::StatusOr<std::unique_ptr<Store>> s = Store::Open("/var/lib/mural/coordinator.db");
//   int64_t job = *(*s)->CreateJob(record);   // a JobRecord: spec text, plan text, scale
//   bool fresh = *(*s)->PutResult(job, {Phase::PHASE_TRAIN, 3, 17}, bytes);  // false: had it
//
// Results are stored per task: a row holds a run of consecutive trials of a phase and
// opponent count (a serialized mural.v1.TrialResults), keyed by (job, phase, opponent count,
// first index), so a task of 64 trials costs one row, not 64. A trial's result never
// changes (the driver asks for each once, with its plan state fixed), so a restarted
// coordinator replays its driver and finds every acknowledged result again, whatever task
// size either run used. Rows of a file written before runs (the results table, one trial
// each) are read as runs of one.
// Phases and job states are stored by their names (experiment/states.h), so the file reads
// well in the sqlite3 shell; a name this build does not know is DATA_LOSS on reading.
// Thread-safe: one connection, its calls serialized by the store's own lock.
#ifndef MURAL_COORDINATOR_STORE_H_
#define MURAL_COORDINATOR_STORE_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "experiment/states.h"

struct sqlite3;

namespace mural::coordinator {
class Statement;
}

namespace mural::coordinator {

struct JobRecord {
  int64_t id = 0;
  std::string spec;  // text-format ExperimentSpec
  std::string plan;  // MuRAL-PL text of the skeletal plan
  double scale = 1;
  experiment::JobState state = experiment::JobState::JOB_STATE_SUBMITTED;
  std::string reason;  // why it failed or was cancelled
  int64_t created_unix = 0;
};

struct ResultKey {
  experiment::Phase phase = experiment::Phase::PHASE_TRAIN;
  int opponents = 0;
  int index = 0;
  // A refinement round's (§6.1 item 2; experiment::TrialRequest::round), 0 for the
  // pipeline. Stored in the phase column as "train@2" (PhaseColumn), so a store of jobs from
  // before rounds reads as it did.
  int round = 0;
  friend bool operator<(const ResultKey& a, const ResultKey& b) {
    return std::tie(a.round, a.phase, a.opponents, a.index) <
           std::tie(b.round, b.phase, b.opponents, b.index);
  }
};

class Store {
 public:
  static absl::StatusOr<std::unique_ptr<Store>> Open(const std::string& path);
  // Copies the file at `from` to `to` with SQLite's online backup: a consistent snapshot
  // even while a coordinator writes it (WAL), taken without opening it as a Store (no new
  // epoch). Written to `to`.partial and renamed, so `to` is whole or absent; an existing
  // `to` is ALREADY_EXISTS. The copy passes integrity_check, or it is removed and the
  // error says so. On success, how many jobs and stored trials the copy holds.
  struct BackupSummary {
    int64_t jobs = 0, trials = 0;
  };
  static absl::StatusOr<BackupSummary> Backup(const std::string& from, const std::string& to);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  absl::StatusOr<int64_t> CreateJob(const JobRecord& job);
  // NOT_FOUND for an unknown job.
  absl::Status SetJobState(int64_t job, experiment::JobState state, const std::string& reason = "");
  absl::StatusOr<JobRecord> GetJob(int64_t job);
  absl::StatusOr<std::vector<JobRecord>> ListJobs();

  // Stores a trial's serialized result (a run of one). true when stored now; false when a
  // run starting at the key was already there (the first stays: repeated reports change
  // nothing). NOT_FOUND for a job the store does not hold (PutResults: and nothing of the
  // batch is stored).
  absl::StatusOr<bool> PutResult(int64_t job, const ResultKey& key, const std::string& result);
  // Every stored trial's serialized result, by trial.
  absl::StatusOr<std::map<ResultKey, std::string>> Results(int64_t job);
  // The stored results of trials first, first + 1, ... of a phase and opponent count, up to
  // `count` of them, stopping at the first missing one.
  absl::StatusOr<std::vector<std::string>> ResultRun(int64_t job, experiment::Phase phase,
                                                     int round, int opponents, int first,
                                                     int count);
  // Trials stored (a trial stored twice, by runs that overlap, counts twice).
  absl::StatusOr<int64_t> ResultCount(int64_t job);
  // Several runs in one transaction (one fsync): what group commit hands over. A run:
  // `count` trials from key.index, `results` a serialized mural.v1.TrialResults of them.
  struct NewResult {
    int64_t job;
    ResultKey key;
    int count = 1;
    std::string results;
  };

  absl::StatusOr<std::vector<bool>> PutResults(const std::vector<NewResult>& results);

  // A finished job's files (merged.mpl, report.json, ...), replaced when written again.
  absl::Status PutOutput(int64_t job, const std::string& name, const std::string& text);
  absl::StatusOr<std::string> GetOutput(int64_t job, const std::string& name);

  // Every Open of the file is a new epoch, greater than all before it (persisted): what the
  // coordinator builds task ids from, so none repeats across restarts.
  int64_t epoch() const { return epoch_; }

  // PRAGMA integrity_check: "ok" for a sound file.
  absl::StatusOr<std::string> IntegrityCheck();

 private:
  explicit Store(sqlite3* db) : db_(db) {}
  absl::Status Exec(const char* sql);
  // The trials of every run of `job` (of both tables), each handed to `each` with its key;
  // with a range, only those of runs that reach into it (and some before it).
  struct RunRange {
    experiment::Phase phase;
    int round, opponents, first, count;
  };
  absl::Status ForEachRun(int64_t job, const std::optional<RunRange>& range,
                          const std::function<void(const ResultKey&, std::string&&)>& each)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // The most trials one stored run of `job` holds (1 with none), known once asked for.
  absl::StatusOr<int64_t> LongestRun(int64_t job) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // One statement in a BEGIN IMMEDIATE transaction, committed (or rolled back on error);
  // the rows it changed.
  absl::StatusOr<int> Write(const char* sql, const std::function<void(Statement&)>& bind);
  absl::Mutex mu_;
  std::map<int64_t, int64_t> longest_run_ ABSL_GUARDED_BY(mu_);  // job -> LongestRun
  sqlite3* db_;
  int64_t epoch_ = 0;
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_STORE_H_
