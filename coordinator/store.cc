#include "coordinator/store.h"

#include <sqlite3.h>

#include <ctime>
#include <filesystem>
#include <functional>
#include <optional>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "base/status_macros.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"

namespace mural::coordinator {

// A prepared statement, finalized on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  absl::Status status() const {
    return rc_ == SQLITE_OK ? absl::OkStatus()
                            : absl::InternalError(absl::StrCat("sqlite: ", sqlite3_errmsg(db_)));
  }
  void Bind(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  void Bind(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
  void Bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  void BindBlob(int i, const std::string& v) {
    sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  // For the next row of a batch: the same statement, bindings cleared.
  void Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  // SQLITE_ROW, SQLITE_DONE or an error code.
  int Step() { return sqlite3_step(stmt_); }
  int64_t Int(int col) { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) { return sqlite3_column_double(stmt_, col); }
  std::string Text(int col) {
    const void* p = sqlite3_column_blob(stmt_, col);
    const int n = sqlite3_column_bytes(stmt_, col);
    return p ? std::string(static_cast<const char*>(p), static_cast<size_t>(n)) : std::string();
  }
  absl::Status Error() const {
    return absl::InternalError(absl::StrCat("sqlite: ", sqlite3_errmsg(db_)));
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int rc_;
};

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs(
  id INTEGER PRIMARY KEY,
  spec TEXT NOT NULL,
  plan TEXT NOT NULL,
  scale REAL NOT NULL,
  state TEXT NOT NULL,
  reason TEXT NOT NULL DEFAULT '',
  created_unix INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS results(
  job INTEGER NOT NULL REFERENCES jobs(id),
  phase TEXT NOT NULL,
  opponents INTEGER NOT NULL,
  idx INTEGER NOT NULL,
  result BLOB NOT NULL,
  PRIMARY KEY(job, phase, opponents, idx));
CREATE TABLE IF NOT EXISTS result_runs(
  job INTEGER NOT NULL REFERENCES jobs(id),
  phase TEXT NOT NULL,
  opponents INTEGER NOT NULL,
  idx INTEGER NOT NULL,
  count INTEGER NOT NULL,
  results BLOB NOT NULL,
  PRIMARY KEY(job, phase, opponents, idx));
CREATE TABLE IF NOT EXISTS meta(
  key TEXT PRIMARY KEY,
  value INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS outputs(
  job INTEGER NOT NULL REFERENCES jobs(id),
  name TEXT NOT NULL,
  text BLOB NOT NULL,
  PRIMARY KEY(job, name));
)sql";

// mural.v1.TrialResults on the wire: field 1, length-delimited, once per trial. Written and
// split here without parsing the trials: the store keeps their bytes as they came.
constexpr uint32_t kRunTag = (1 << 3) | 2;

std::string RunOfOne(const std::string& trial) {
  std::string out;
  {
    google::protobuf::io::StringOutputStream stream(&out);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.WriteTag(kRunTag);
    coded.WriteVarint32(static_cast<uint32_t>(trial.size()));
    coded.WriteRaw(trial.data(), static_cast<int>(trial.size()));
  }
  return out;
}

// A run's trials' bytes, or nullopt for a blob that is not a TrialResults of trials only.
std::optional<std::vector<std::string>> SplitRun(const std::string& run) {
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const uint8_t*>(run.data()),
                                            static_cast<int>(run.size()));
  std::vector<std::string> trials;
  while (uint32_t tag = in.ReadTag()) {
    uint32_t size = 0;
    std::string& trial = trials.emplace_back();
    if (tag != kRunTag || !in.ReadVarint32(&size) ||
        !in.ReadString(&trial, static_cast<int>(size))) {
      return std::nullopt;
    }
  }
  if (!in.ConsumedEntireMessage()) return std::nullopt;
  return trials;
}

absl::StatusOr<JobRecord> JobFrom(Statement& s) {
  const std::string state = s.Text(4);
  std::optional<experiment::JobState> parsed = experiment::ParseJobStateName(state);
  if (!parsed) {
    return absl::DataLossError(
        absl::StrCat("job ", s.Int(0), " has the unknown state \"", state, "\" in the store"));
  }
  return JobRecord{s.Int(0), s.Text(1), s.Text(2), s.Double(3), *parsed, s.Text(5), s.Int(6)};
}

}  // namespace

absl::StatusOr<std::unique_ptr<Store>> Store::Open(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string why = db ? sqlite3_errmsg(db) : "out of memory";
    // The system's reason decides the code: a missing directory is NOT_FOUND, a read-only
    // one PERMISSION_DENIED; without one (out of memory) it is RESOURCE_EXHAUSTED.
    const int err = db ? sqlite3_system_errno(db) : 0;
    sqlite3_close(db);
    return absl::Status(err ? absl::ErrnoToStatusCode(err) : absl::StatusCode::kResourceExhausted,
                        absl::StrCat(path, ": ", why));
  }
  std::unique_ptr<Store> store(new Store(db));
  sqlite3_busy_timeout(db, 5000);
  for (const char* pragma :
       {"PRAGMA journal_mode=WAL", "PRAGMA synchronous=FULL", "PRAGMA foreign_keys=ON"}) {
    MURAL_RETURN_IF_ERROR(store->Exec(pragma));
  }
  MURAL_RETURN_IF_ERROR(store->Exec(kSchema));
  // This opening's epoch: one more than any before, committed before anyone is told.
  const char* bump =
      "INSERT INTO meta(key, value) VALUES('epoch', 1) "
      "ON CONFLICT(key) DO UPDATE SET value = value + 1";
  MURAL_RETURN_IF_ERROR(store->Write(bump, [](Statement&) {}).status());
  Statement st(db, "SELECT value FROM meta WHERE key = 'epoch'");
  MURAL_RETURN_IF_ERROR(st.status());
  if (st.Step() != SQLITE_ROW) return st.Error();
  store->epoch_ = st.Int(0);
  return store;
}

Store::~Store() { sqlite3_close(db_); }

namespace {

// An sqlite3 handle closed on scope exit.
struct Db {
  sqlite3* db = nullptr;
  ~Db() { sqlite3_close(db); }
  absl::Status Error(const std::string& path) const {
    return absl::InternalError(absl::StrCat(path, ": ", db ? sqlite3_errmsg(db) : "out of memory"));
  }
};

absl::StatusOr<int64_t> CountOf(sqlite3* db, const char* sql) {
  Statement st(db, sql);
  MURAL_RETURN_IF_ERROR(st.status());
  if (st.Step() != SQLITE_ROW) return st.Error();
  return st.Int(0);
}

}  // namespace

absl::StatusOr<Store::BackupSummary> Store::Backup(const std::string& from, const std::string& to) {
  if (std::filesystem::exists(to)) {
    return absl::AlreadyExistsError(absl::StrCat(to, " exists: give a new file"));
  }
  Db src;
  if (sqlite3_open_v2(from.c_str(), &src.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    return absl::NotFoundError(absl::StrCat(from, ": ", src.db ? sqlite3_errmsg(src.db) : "?"));
  }
  sqlite3_busy_timeout(src.db, 5000);
  // Not a coordinator's file (or not SQLite at all): say so rather than copy it.
  if (absl::StatusOr<int64_t> tables = CountOf(
          src.db, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = 'jobs'");
      !tables.ok() || *tables == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(from, ": not a coordinator's database (no jobs table)"));
  }
  const std::string partial = to + ".partial";
  std::filesystem::remove(partial);
  absl::Status status;
  {
    Db dst;
    if (sqlite3_open_v2(partial.c_str(), &dst.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                        nullptr) != SQLITE_OK) {
      return dst.Error(partial);
    }
    sqlite3_backup* b = sqlite3_backup_init(dst.db, "main", src.db, "main");
    if (b == nullptr) return dst.Error(partial);
    int rc;
    // All pages in one step; a writer holding the file only briefly is waited out.
    while ((rc = sqlite3_backup_step(b, -1)) == SQLITE_BUSY || rc == SQLITE_LOCKED) {
      sqlite3_sleep(10);
    }
    sqlite3_backup_finish(b);
    if (rc != SQLITE_DONE) status = dst.Error(partial);
    if (status.ok()) {
      absl::StatusOr<int64_t> ok = CountOf(dst.db,
                                           "SELECT COUNT(*) FROM pragma_integrity_check "
                                           "WHERE integrity_check != 'ok'");
      if (!ok.ok() || *ok != 0)
        status =
            absl::DataLossError(absl::StrCat(partial, ": the copy fails integrity_check; removed"));
    }
  }
  if (!status.ok()) {
    std::filesystem::remove(partial);
    return status;
  }
  std::error_code ec;
  std::filesystem::rename(partial, to, ec);
  if (ec)
    return absl::InternalError(absl::StrCat("rename ", partial, " to ", to, ": ", ec.message()));
  Db copy;
  if (sqlite3_open_v2(to.c_str(), &copy.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    return copy.Error(to);
  }
  BackupSummary summary;
  MURAL_ASSIGN_OR_RETURN(summary.jobs, CountOf(copy.db, "SELECT COUNT(*) FROM jobs"));
  // A file of an older coordinator may lack result_runs (it is made at Open).
  absl::StatusOr<int64_t> runs =
      CountOf(copy.db, "SELECT COALESCE(SUM(count), 0) FROM result_runs");
  absl::StatusOr<int64_t> rows = CountOf(copy.db, "SELECT COUNT(*) FROM results");
  summary.trials = (runs.ok() ? *runs : 0) + (rows.ok() ? *rows : 0);
  return summary;
}

absl::Status Store::Exec(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string why = error ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    return absl::InternalError(absl::StrCat("sqlite: ", why));
  }
  return absl::OkStatus();
}

absl::StatusOr<int> Store::Write(const char* sql, const std::function<void(Statement&)>& bind) {
  MURAL_RETURN_IF_ERROR(Exec("BEGIN IMMEDIATE"));
  int changes = 0;
  absl::Status status;
  {
    Statement st(db_, sql);
    status = st.status();
    if (status.ok()) {
      bind(st);
      if (st.Step() != SQLITE_DONE) status = st.Error();
      changes = sqlite3_changes(db_);
    }
  }
  if (!status.ok()) {
    // The first error is the one to report; should the rollback fail too, SQLite rolls the
    // transaction back itself when the next BEGIN finds it open (Exec reports that one).
    (void)Exec("ROLLBACK");
    return status;
  }
  MURAL_RETURN_IF_ERROR(Exec("COMMIT"));
  return changes;
}

absl::StatusOr<int64_t> Store::CreateJob(const JobRecord& job) {
  absl::MutexLock lock(&mu_);
  const int64_t created =
      job.created_unix ? job.created_unix : static_cast<int64_t>(std::time(nullptr));
  auto bind = [&](Statement& st) {
    st.Bind(1, job.spec);
    st.Bind(2, job.plan);
    st.Bind(3, job.scale);
    st.Bind(4, experiment::JobStateName(job.state));
    st.Bind(5, job.reason);
    st.Bind(6, created);
  };
  const char* insert =
      "INSERT INTO jobs(spec, plan, scale, state, reason, created_unix) VALUES(?, ?, ?, ?, ?, ?)";
  MURAL_RETURN_IF_ERROR(Write(insert, bind).status());
  return sqlite3_last_insert_rowid(db_);
}

absl::Status Store::SetJobState(int64_t job, experiment::JobState state,
                                const std::string& reason) {
  absl::MutexLock lock(&mu_);
  auto bind = [&](Statement& st) {
    st.Bind(1, experiment::JobStateName(state));
    st.Bind(2, reason);
    st.Bind(3, job);
  };
  MURAL_ASSIGN_OR_RETURN(const int changed,
                         Write("UPDATE jobs SET state = ?, reason = ? WHERE id = ?", bind));
  if (changed == 0) return absl::NotFoundError(absl::StrCat("no job ", job));
  return absl::OkStatus();
}

absl::StatusOr<JobRecord> Store::GetJob(int64_t job) {
  absl::MutexLock lock(&mu_);
  Statement st(db_,
               "SELECT id, spec, plan, scale, state, reason, created_unix FROM jobs WHERE id = ?");
  MURAL_RETURN_IF_ERROR(st.status());
  st.Bind(1, job);
  const int rc = st.Step();
  if (rc == SQLITE_ROW) return JobFrom(st);
  if (rc == SQLITE_DONE) return absl::NotFoundError(absl::StrCat("no job ", job));
  return st.Error();
}

absl::StatusOr<std::vector<JobRecord>> Store::ListJobs() {
  absl::MutexLock lock(&mu_);
  Statement st(db_,
               "SELECT id, spec, plan, scale, state, reason, created_unix FROM jobs ORDER BY id");
  MURAL_RETURN_IF_ERROR(st.status());
  std::vector<JobRecord> out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    MURAL_ASSIGN_OR_RETURN(JobRecord job, JobFrom(st));
    out.push_back(std::move(job));
  }
  if (rc != SQLITE_DONE) return st.Error();
  return out;
}

namespace {

// The phase column of a result: the phase's name, and "@round" for a refinement round's.
std::string PhaseColumn(experiment::Phase phase, int round) {
  const std::string name = experiment::PhaseName(phase);
  return round > 0 ? absl::StrCat(name, "@", round) : name;
}

// PhaseColumn read back; nullopt for a name no phase has.
std::optional<std::pair<experiment::Phase, int>> ParsePhaseColumn(absl::string_view column) {
  int round = 0;
  const size_t at = column.find('@');
  if (at != absl::string_view::npos) {
    if (!absl::SimpleAtoi(column.substr(at + 1), &round) || round <= 0) return std::nullopt;
    column = column.substr(0, at);
  }
  std::optional<experiment::Phase> phase = experiment::ParsePhaseName(std::string(column));
  if (!phase) return std::nullopt;
  return std::pair{*phase, round};
}

}  // namespace

absl::StatusOr<bool> Store::PutResult(int64_t job, const ResultKey& key,
                                      const std::string& result) {
  MURAL_ASSIGN_OR_RETURN(const std::vector<bool> stored,
                         PutResults({{job, key, 1, RunOfOne(result)}}));
  return stored[0];
}

absl::StatusOr<std::vector<bool>> Store::PutResults(const std::vector<NewResult>& results) {
  absl::MutexLock lock(&mu_);
  MURAL_RETURN_IF_ERROR(Exec("BEGIN IMMEDIATE"));
  std::vector<bool> stored;
  absl::Status status;
  {
    Statement st(db_,
                 "INSERT OR IGNORE INTO result_runs(job, phase, opponents, idx, count, results) "
                 "VALUES(?, ?, ?, ?, ?, ?)");
    status = st.status();
    for (size_t i = 0; status.ok() && i < results.size(); ++i) {
      const NewResult& r = results[i];
      st.Reset();
      st.Bind(1, r.job);
      st.Bind(2, PhaseColumn(r.key.phase, r.key.round));
      st.Bind(3, static_cast<int64_t>(r.key.opponents));
      st.Bind(4, static_cast<int64_t>(r.key.index));
      st.Bind(5, static_cast<int64_t>(r.count));
      st.BindBlob(6, r.results);
      if (st.Step() != SQLITE_DONE) {
        // The job's foreign key: a result of a job the store does not hold.
        status = sqlite3_extended_errcode(db_) == SQLITE_CONSTRAINT_FOREIGNKEY
                     ? absl::NotFoundError(absl::StrCat("no job ", r.job))
                     : st.Error();
      } else {
        stored.push_back(sqlite3_changes(db_) > 0);
      }
    }
  }
  if (!status.ok()) {
    // The first error is the one to report; should the rollback fail too, SQLite rolls the
    // transaction back itself when the next BEGIN finds it open (Exec reports that one).
    (void)Exec("ROLLBACK");
    return status;
  }
  MURAL_RETURN_IF_ERROR(Exec("COMMIT"));
  for (const NewResult& r : results) {
    if (auto it = longest_run_.find(r.job); it != longest_run_.end()) {
      it->second = std::max<int64_t>(it->second, r.count);
    }
  }
  return stored;
}

absl::Status Store::ForEachRun(int64_t job, const std::optional<RunRange>& range,
                               const std::function<void(const ResultKey&, std::string&&)>& each) {
  // ?1 job; with a range ?2 phase, ?3 opponents, ?4 first, ?5 end, ?6 the earliest first a
  // run reaching `first` can have (first - the job's longest run + 1).
  const char* all =
      "SELECT phase, opponents, idx, 1, result, 0 FROM results WHERE job = ?1 "
      "UNION ALL SELECT phase, opponents, idx, count, results, 1 FROM result_runs WHERE job = ?1";
  const char* ranged =
      "SELECT phase, opponents, idx, 1, result, 0 FROM results WHERE job = ?1 AND phase = ?2 "
      "AND opponents = ?3 AND idx >= ?4 AND idx < ?5 "
      "UNION ALL SELECT phase, opponents, idx, count, results, 1 FROM result_runs "
      "WHERE job = ?1 AND phase = ?2 AND opponents = ?3 AND idx >= ?6 AND idx < ?5 "
      "AND idx + count > ?4";
  Statement st(db_, range ? ranged : all);
  MURAL_RETURN_IF_ERROR(st.status());
  st.Bind(1, job);
  if (range) {
    MURAL_ASSIGN_OR_RETURN(const int64_t longest, LongestRun(job));
    st.Bind(2, PhaseColumn(range->phase, range->round));
    st.Bind(3, static_cast<int64_t>(range->opponents));
    st.Bind(4, static_cast<int64_t>(range->first));
    st.Bind(5, static_cast<int64_t>(range->first) + range->count);
    st.Bind(6, static_cast<int64_t>(range->first) - longest + 1);
  }
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    const std::string name = st.Text(0);
    std::optional<std::pair<experiment::Phase, int>> phase = ParsePhaseColumn(name);
    if (!phase) {
      return absl::DataLossError(
          absl::StrCat("job ", job, " has a result of the unknown phase \"", name, "\""));
    }
    const ResultKey key{phase->first, static_cast<int>(st.Int(1)), static_cast<int>(st.Int(2)),
                        phase->second};
    const int64_t count = st.Int(3);
    if (st.Int(5) == 0) {  // a row of the results table: one trial's bytes
      each(key, st.Text(4));
      continue;
    }
    std::optional<std::vector<std::string>> trials = SplitRun(st.Text(4));
    if (!trials || static_cast<int64_t>(trials->size()) != count) {
      return absl::DataLossError(absl::StrCat("job ", job, ": the stored run of ", count,
                                              " trials from ", name, " ", key.opponents, " ",
                                              key.index, " does not hold them"));
    }
    for (size_t j = 0; j < trials->size(); ++j) {
      each({key.phase, key.opponents, key.index + static_cast<int>(j), key.round},
           std::move((*trials)[j]));
    }
  }
  if (rc != SQLITE_DONE) return st.Error();
  return absl::OkStatus();
}

absl::StatusOr<int64_t> Store::LongestRun(int64_t job) {
  auto it = longest_run_.find(job);
  if (it != longest_run_.end()) return it->second;
  Statement st(db_, "SELECT COALESCE(MAX(count), 1) FROM result_runs WHERE job = ?");
  MURAL_RETURN_IF_ERROR(st.status());
  st.Bind(1, job);
  if (st.Step() != SQLITE_ROW) return st.Error();
  return longest_run_[job] = std::max<int64_t>(1, st.Int(0));
}

absl::StatusOr<std::map<ResultKey, std::string>> Store::Results(int64_t job) {
  absl::MutexLock lock(&mu_);
  std::map<ResultKey, std::string> out;
  MURAL_RETURN_IF_ERROR(ForEachRun(job, std::nullopt, [&](const ResultKey& key, std::string&& r) {
    out.try_emplace(key, std::move(r));  // runs that overlap hold the same trial's bytes
  }));
  return out;
}

absl::StatusOr<std::vector<std::string>> Store::ResultRun(int64_t job, experiment::Phase phase,
                                                          int round, int opponents, int first,
                                                          int count) {
  absl::MutexLock lock(&mu_);
  std::map<int, std::string> found;
  MURAL_RETURN_IF_ERROR(ForEachRun(job, RunRange{phase, round, opponents, first, count},
                                   [&](const ResultKey& key, std::string&& r) {
                                     if (key.index >= first && key.index - first < count) {
                                       found.try_emplace(key.index, std::move(r));
                                     }
                                   }));
  std::vector<std::string> out;
  for (auto it = found.begin();
       it != found.end() && it->first == first + static_cast<int>(out.size()); ++it) {
    out.push_back(std::move(it->second));  // up to the first gap
  }
  return out;
}

absl::StatusOr<int64_t> Store::ResultCount(int64_t job) {
  absl::MutexLock lock(&mu_);
  Statement st(db_,
               "SELECT (SELECT COUNT(*) FROM results WHERE job = ?1) + "
               "(SELECT COALESCE(SUM(count), 0) FROM result_runs WHERE job = ?1)");
  MURAL_RETURN_IF_ERROR(st.status());
  st.Bind(1, job);
  if (st.Step() != SQLITE_ROW) return st.Error();
  return st.Int(0);
}
absl::Status Store::PutOutput(int64_t job, const std::string& name, const std::string& text) {
  absl::MutexLock lock(&mu_);
  return Write("INSERT OR REPLACE INTO outputs(job, name, text) VALUES(?, ?, ?)",
               [&](Statement& st) {
                 st.Bind(1, job);
                 st.Bind(2, name);
                 st.BindBlob(3, text);
               })
      .status();
}

absl::StatusOr<std::string> Store::GetOutput(int64_t job, const std::string& name) {
  absl::MutexLock lock(&mu_);
  Statement st(db_, "SELECT text FROM outputs WHERE job = ? AND name = ?");
  MURAL_RETURN_IF_ERROR(st.status());
  st.Bind(1, job);
  st.Bind(2, name);
  const int rc = st.Step();
  if (rc == SQLITE_ROW) return st.Text(0);
  if (rc == SQLITE_DONE) {
    return absl::NotFoundError(absl::StrCat("job ", job, " has no ", name));
  }
  return st.Error();
}

absl::StatusOr<std::string> Store::IntegrityCheck() {
  absl::MutexLock lock(&mu_);
  Statement st(db_, "PRAGMA integrity_check");
  MURAL_RETURN_IF_ERROR(st.status());
  std::string out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) {
    if (!out.empty()) out += "\n";
    out += st.Text(0);
  }
  if (rc != SQLITE_DONE) return st.Error();
  return out;
}

}  // namespace mural::coordinator
