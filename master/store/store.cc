#include "master/store/store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <bit>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace simloid::store {
namespace {

namespace fs = std::filesystem;

// Schema history. Entry k upgrades version k to k+1 (entry 0 creates version 1). Only ever
// append: a released database must always migrate forward.
const char* const kMigrations[] = {
    // 1: first layout.
    R"sql(
CREATE TABLE meta(
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL);
CREATE TABLE runs(
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL,
  setup_text  TEXT NOT NULL,
  setup_hash  TEXT NOT NULL,
  seed        INTEGER NOT NULL,
  state       TEXT NOT NULL CHECK(state IN ('running','paused','stopped','finished')),
  generation  INTEGER NOT NULL DEFAULT 0,
  evaluations INTEGER NOT NULL DEFAULT 0,
  duplicates  INTEGER NOT NULL DEFAULT 0,
  stale       INTEGER NOT NULL DEFAULT 0,
  created_at  REAL NOT NULL,
  finished_at REAL,
  stop_reason TEXT NOT NULL DEFAULT '');
CREATE INDEX runs_by_name ON runs(name);
CREATE TABLE generations(
  run_id      INTEGER NOT NULL REFERENCES runs(id),
  generation  INTEGER NOT NULL,
  state       TEXT NOT NULL CHECK(state IN ('evaluating','done')),
  best        REAL,
  mean        REAL,
  min         REAL,
  best_index  INTEGER,
  evaluations INTEGER NOT NULL DEFAULT 0,
  started_at  REAL NOT NULL,
  finished_at REAL,
  PRIMARY KEY(run_id, generation)) WITHOUT ROWID;
CREATE TABLE individuals(
  run_id       INTEGER NOT NULL REFERENCES runs(id),
  generation   INTEGER NOT NULL,
  idx          INTEGER NOT NULL,
  genome       BLOB NOT NULL,
  status       TEXT NOT NULL CHECK(status IN ('pending','done','failed')),
  fitness      REAL,
  origin       TEXT NOT NULL,
  parent_a     INTEGER,
  parent_b     INTEGER,
  mutated      INTEGER NOT NULL DEFAULT 0,
  episode_seed INTEGER NOT NULL,
  attempts     INTEGER NOT NULL DEFAULT 0,
  worker       TEXT,
  build_id     TEXT,
  abort_reason TEXT,
  steps        INTEGER,
  sim_seconds  REAL,
  wall_seconds REAL,
  finished_at  REAL,
  PRIMARY KEY(run_id, generation, idx)) WITHOUT ROWID;
CREATE TABLE workers(
  name             TEXT PRIMARY KEY,
  host             TEXT NOT NULL,
  pid              INTEGER NOT NULL,
  cores            INTEGER NOT NULL,
  build_id         TEXT NOT NULL,
  first_seen       REAL NOT NULL,
  last_seen        REAL NOT NULL,
  evaluations      INTEGER NOT NULL DEFAULT 0,
  evals_per_second REAL NOT NULL DEFAULT 0,
  attached         INTEGER NOT NULL DEFAULT 0);
CREATE TABLE events(
  id     INTEGER PRIMARY KEY,
  time   REAL NOT NULL,
  run_id INTEGER,
  kind   TEXT NOT NULL,
  detail TEXT NOT NULL DEFAULT '');
)sql",
    // 2: aggregates of the last completed generation in runs, so that status reads one row per
    // run however long the run is.
    R"sql(
ALTER TABLE runs ADD COLUMN best_fitness REAL;
ALTER TABLE runs ADD COLUMN mean_fitness REAL;
ALTER TABLE runs ADD COLUMN evals_per_second REAL NOT NULL DEFAULT 0;
UPDATE runs SET
  best_fitness = (SELECT best FROM generations g WHERE g.run_id = runs.id AND g.state = 'done'
                  ORDER BY g.generation DESC LIMIT 1),
  mean_fitness = (SELECT mean FROM generations g WHERE g.run_id = runs.id AND g.state = 'done'
                  ORDER BY g.generation DESC LIMIT 1);
CREATE INDEX events_by_run ON events(run_id, id);
)sql",
    // 3: the optimizer behind the seam (master/evolution/optimizer.h): its state with every
    // generation, its step size, and per run the algorithm and its restarts. Runs from before
    // were GA runs, whose state is empty (NULL).
    R"sql(
ALTER TABLE generations ADD COLUMN optimizer_state BLOB;
ALTER TABLE generations ADD COLUMN sigma REAL;
ALTER TABLE runs ADD COLUMN algorithm TEXT NOT NULL DEFAULT 'GA';
ALTER TABLE runs ADD COLUMN sigma REAL;
ALTER TABLE runs ADD COLUMN restarts INTEGER NOT NULL DEFAULT 0;
)sql",
    // 4: robust fitness (issue 7): each of a genome's K episode fitnesses, little-endian
    // float64 like the genome; NULL for one episode.
    R"sql(
ALTER TABLE individuals ADD COLUMN episode_fitness BLOB;
)sql",
    // 5: the files setups name, by content; runs' setups name them "sha256:HEX"; and
    // why a run paused itself.
    R"sql(
CREATE TABLE files(
  hash       TEXT PRIMARY KEY,
  size       INTEGER NOT NULL,
  content    BLOB NOT NULL,
  created_at REAL NOT NULL);
ALTER TABLE runs ADD COLUMN error TEXT NOT NULL DEFAULT '';
)sql",
};
static_assert(std::size(kMigrations) == kSchemaVersion);

constexpr int kBusyTimeoutMs = 5000;  // a reader's brief WAL-index lock, never a long wait

constexpr char kSqliteMagic[] = "SQLite format 3";  // 16 bytes with the NUL

int64_t AsInt(uint64_t v) { return std::bit_cast<int64_t>(v); }
uint64_t AsUint(int64_t v) { return std::bit_cast<uint64_t>(v); }

std::string Untouched(const std::string& path) {
  return "; refusing to use it (" + path + " is left untouched)";
}

// Whether a file could be created beside `path` (false on a read-only mount, even for root).
bool DirectoryWritable(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  return access(dir.c_str(), W_OK) == 0;
}

// file: URI for sqlite3_open_v2 with immutable=1; the path is percent-encoded (RFC 3986) so
// that '?', '#' or '%' in a file name stay part of the name.
std::string ImmutableUri(const std::string& path) {
  std::string uri = "file:";
  for (unsigned char c : fs::absolute(path).string()) {
    if (std::isalnum(c) || std::strchr("/-._~", c)) {
      uri += static_cast<char>(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      uri += hex;
    }
  }
  return uri + "?immutable=1";
}

}  // namespace

const char* StateName(RunState state) {
  switch (state) {
    case RunState::kRunning: return "running";
    case RunState::kPaused: return "paused";
    case RunState::kStopped: return "stopped";
    case RunState::kFinished: return "finished";
  }
  std::abort();
}

const char* StateName(GenerationState state) {
  switch (state) {
    case GenerationState::kEvaluating: return "evaluating";
    case GenerationState::kDone: return "done";
  }
  std::abort();
}

const char* StateName(ItemStatus status) {
  switch (status) {
    case ItemStatus::kPending: return "pending";
    case ItemStatus::kDone: return "done";
    case ItemStatus::kFailed: return "failed";
  }
  std::abort();
}

double UnixNow() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

std::optional<int64_t> ParseRunNumber(const std::string& key) {
  if (key.empty() || key.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  int64_t number = 0;
  const auto [end, ec] = std::from_chars(key.data(), key.data() + key.size(), number);
  if (ec != std::errc() || end != key.data() + key.size()) return std::nullopt;
  return number;
}

std::string EncodeGenome(const std::vector<double>& genome) {
  std::string out(genome.size() * 8, '\0');
  for (size_t i = 0; i < genome.size(); ++i) {
    uint64_t bits = std::bit_cast<uint64_t>(genome[i]);
    if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap64(bits);
    std::memcpy(out.data() + 8 * i, &bits, 8);
  }
  return out;
}

std::vector<double> DecodeGenome(const void* data, size_t bytes) {
  std::vector<double> genome(bytes / 8);
  const char* p = static_cast<const char*>(data);
  for (size_t i = 0; i < genome.size(); ++i) {
    uint64_t bits;
    std::memcpy(&bits, p + 8 * i, 8);
    if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap64(bits);
    genome[i] = std::bit_cast<double>(bits);
  }
  return genome;
}

// A cached prepared statement, bound left to right; reset when it goes out of scope.
class Store::Stmt {
 public:
  explicit Stmt(sqlite3_stmt* s) : s_(s) {}
  ~Stmt() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  Stmt& Int(int64_t v) {
    sqlite3_bind_int64(s_, ++n_, v);
    return *this;
  }
  // NaN has no SQLite representation (it would silently become NULL): write NULL explicitly.
  Stmt& Real(std::optional<double> v) {
    if (v && !std::isnan(*v))
      sqlite3_bind_double(s_, ++n_, *v);
    else
      sqlite3_bind_null(s_, ++n_);
    return *this;
  }
  Stmt& Text(const std::string& v) {
    sqlite3_bind_text(s_, ++n_, v.data(), static_cast<int>(v.size()), SQLITE_STATIC);
    return *this;
  }
  // Names with static storage (StateName), bound without a copy.
  Stmt& Text(const char* v) {
    sqlite3_bind_text(s_, ++n_, v, -1, SQLITE_STATIC);
    return *this;
  }
  Stmt& OptText(const std::string& v) { return v.empty() ? Null() : Text(v); }
  Stmt& Blob(const std::string& v) {
    sqlite3_bind_blob(s_, ++n_, v.data(), static_cast<int>(v.size()), SQLITE_STATIC);
    return *this;
  }
  Stmt& Null() {
    sqlite3_bind_null(s_, ++n_);
    return *this;
  }
  int Step() { return sqlite3_step(s_); }

  int64_t ColInt(int i) const { return sqlite3_column_int64(s_, i); }
  double ColReal(int i) const { return sqlite3_column_double(s_, i); }
  bool IsNull(int i) const { return sqlite3_column_type(s_, i) == SQLITE_NULL; }
  std::optional<double> ColOptReal(int i) const {
    if (IsNull(i)) return std::nullopt;
    return ColReal(i);
  }
  std::string ColText(int i) const {
    const unsigned char* t = sqlite3_column_text(s_, i);
    return t ? std::string(reinterpret_cast<const char*>(t),
                           static_cast<size_t>(sqlite3_column_bytes(s_, i)))
             : std::string();
  }
  const void* ColBlob(int i) const { return sqlite3_column_blob(s_, i); }
  int ColBytes(int i) const { return sqlite3_column_bytes(s_, i); }
  // A BLOB as bytes (files' contents).
  std::string ColBlobString(int i) const {
    const void* b = sqlite3_column_blob(s_, i);
    return b ? std::string(static_cast<const char*>(b),
                           static_cast<size_t>(sqlite3_column_bytes(s_, i)))
             : std::string();
  }
  std::vector<double> ColGenome(int i) const {
    const void* b = sqlite3_column_blob(s_, i);
    return DecodeGenome(b, static_cast<size_t>(sqlite3_column_bytes(s_, i)));
  }

 private:
  sqlite3_stmt* s_;
  int n_ = 0;
};

Store::Store(std::string path, sqlite3* db, int lock_fd, Mode mode)
    : path_(std::move(path)), db_(db), lock_fd_(lock_fd), mode_(mode) {}

Store::~Store() {
  if (in_transaction_) Rollback();
  for (auto& [sql, stmt] : statements_) sqlite3_finalize(stmt);
  sqlite3_close(db_);
  // Only after SQLite let go: closing any descriptor of the file drops this process's POSIX
  // locks on it, SQLite's included.
  if (lock_fd_ >= 0) close(lock_fd_);
}

Error Store::SqlError(const std::string& what) const {
  return MakeError(path_ + ": " + what + ": " + sqlite3_errmsg(db_));
}

Status Store::Exec(const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    std::string m = message ? message : sqlite3_errmsg(db_);
    sqlite3_free(message);
    return MakeError(path_ + ": " + m);
  }
  return Status::Ok();
}

Result<sqlite3_stmt*> Store::Prepare(const char* sql) {
  // Call sites pass string literals, so the pointer identifies the statement.
  for (auto& [key, stmt] : statements_)
    if (key == sql) return stmt;
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v3(db_, sql, -1, SQLITE_PREPARE_PERSISTENT, &stmt, nullptr) != SQLITE_OK)
    return SqlError("prepare");
  statements_.emplace_back(sql, stmt);
  return stmt;
}

#define SIMLOID_PREPARE(var, sql)                          \
  auto var##_prepared = Prepare(sql);                      \
  if (!var##_prepared.ok()) return var##_prepared.error(); \
  Stmt var(*var##_prepared)

Status Store::CreateAtVersionForTest(const std::string& path, int version) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) return MakeError("cannot create " + path);
  std::string sql = "BEGIN;";
  for (int v = 0; v < version; ++v) sql += kMigrations[v];
  sql += "PRAGMA application_id = " + std::to_string(kApplicationId) + ";";
  sql += "PRAGMA user_version = " + std::to_string(version) + "; COMMIT;";
  char* message = nullptr;
  int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  std::string m = message ? message : "";
  sqlite3_free(message);
  sqlite3_close(db);
  if (rc != SQLITE_OK) return MakeError(path + ": " + m);
  return Status::Ok();
}

Result<std::unique_ptr<Store>> Store::Open(const std::string& path, Mode mode) {
  const bool read_only = mode == Mode::kReadOnly;
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (!exists && read_only) return MakeError(path + ": no such database");

  // 1. Look at the first bytes ourselves before SQLite does anything with the file: random
  //    data or a text file is refused without ever being opened as a database.
  bool fresh = !exists;
  if (exists) {
    if (!fs::is_regular_file(path, ec))
      return MakeError(path + ": not a regular file" + Untouched(path));
    std::ifstream in(path, std::ios::binary);
    char header[16] = {};
    in.read(header, sizeof header);
    if (in.gcount() == 0) {
      fresh = true;  // an empty file holds nothing to protect
    } else if (in.gcount() < 16 || std::memcmp(header, kSqliteMagic, 16) != 0) {
      return MakeError(path + ": not a SQLite database" + Untouched(path));
    }
  }
  if (fresh && read_only) return MakeError(path + ": empty file, not a Simloid database");

  // 2. Only the master writes: an advisory lock (flock, independent of SQLite's POSIX locks)
  //    held for the Store's lifetime keeps a second master out.
  int lock_fd = -1;
  if (!read_only) {
    lock_fd = ::open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd < 0) return MakeError(path + ": cannot open: " + std::strerror(errno));
    if (flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
      close(lock_fd);
      return MakeError(path + ": in use by another evo-master (only one master may write it)");
    }
  }

  // Opening a WAL-mode file makes SQLite create its -wal/-shm companions; a refused file must
  // not keep ones it did not have.
  const std::string wal = path + "-wal", shm = path + "-shm";
  const bool had_wal = fs::exists(wal, ec), had_shm = fs::exists(shm, ec);

  // A reader of a WAL database needs its -shm index, and creates it if missing. On a read-only
  // mount (a backup, a snapshot, a volume shared read-only) it cannot. Without a -wal file every
  // commit is in the main file and nothing can change it there, so SQLite may read it as
  // immutable (no locks, no index). A -wal without its index cannot be read that way: its
  // commits would be ignored, so that case is refused with the reason.
  std::string open_name = path;
  int uri_flag = 0;
  if (read_only && !had_shm && !DirectoryWritable(path)) {
    if (had_wal && fs::file_size(wal, ec) > 0) {
      return MakeError(path + ": on a read-only folder with a write-ahead log (" + wal +
                       ") but no index (" + shm +
                       "); copy the three files to a writable "
                       "folder, or let evo-master close it cleanly first");
    }
    open_name = ImmutableUri(path);
    uri_flag = SQLITE_OPEN_URI;
  }

  sqlite3* db = nullptr;
  const int flags = (read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE) |
                    (fresh ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_NOMUTEX | uri_flag;
  if (sqlite3_open_v2(open_name.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    std::string m = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    if (lock_fd >= 0) close(lock_fd);
    return MakeError(path + ": cannot open: " + m);
  }
  std::unique_ptr<Store> store(new Store(path, db, lock_fd, mode));
  sqlite3_busy_timeout(db, kBusyTimeoutMs);
  sqlite3_extended_result_codes(db, 1);

  auto refuse = [&](const std::string& message) -> Error {
    store.reset();
    std::error_code ignored;
    if (!had_wal && fs::exists(wal, ignored) && fs::file_size(wal, ignored) == 0)
      fs::remove(wal, ignored);
    if (!had_shm) fs::remove(shm, ignored);
    return MakeError(message);
  };
  if (!fresh) {
    // 3. Validate before writing anything. While validating, closing must not checkpoint a
    //    foreign WAL file into its database.
    sqlite3_db_config(db, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 1, nullptr);
    auto scalar = [&](const char* sql) -> Result<int64_t> {
      sqlite3_stmt* s = nullptr;
      if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) != SQLITE_OK)
        return MakeError(sqlite3_errmsg(db));
      int rc = sqlite3_step(s);
      int64_t v = rc == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 0;
      if (rc != SQLITE_ROW && rc != SQLITE_DONE) {
        std::string m = sqlite3_errmsg(db);
        sqlite3_finalize(s);
        return MakeError(m);
      }
      sqlite3_finalize(s);
      return v;
    };
    auto app = scalar("PRAGMA application_id");
    auto version = scalar("PRAGMA user_version");
    auto tables = scalar("SELECT count(*) FROM sqlite_master");
    if (!app.ok() || !version.ok() || !tables.ok()) {
      const Error& e = !app.ok() ? app.error() : !version.ok() ? version.error() : tables.error();
      return refuse(path + ": damaged or unreadable database (" + e.message + ")" +
                    Untouched(path));
    }
    if (*app != kApplicationId) {
      if (*app != 0 || *tables != 0) {
        return refuse(path +
                      ": a SQLite database, but not a Simloid evolution database "
                      "(application_id " +
                      std::to_string(*app) + ", " + std::to_string(*tables) + " schema objects)" +
                      Untouched(path));
      }
      fresh = true;  // an empty SQLite database: ours to initialize
    } else if (*version > kSchemaVersion) {
      return refuse(path + ": written by a newer evo-master (schema " + std::to_string(*version) +
                    ", this one knows up to " + std::to_string(kSchemaVersion) + ")" +
                    Untouched(path));
    } else if (*version < 1) {
      return refuse(path + ": marked as ours but has no schema version" + Untouched(path));
    }
    if (!fresh && !read_only) {
      // A full check costs a scan at start-up; the master reads this file for days.
      sqlite3_stmt* s = nullptr;
      std::string verdict = "cannot check";
      if (sqlite3_prepare_v2(db, "PRAGMA quick_check", -1, &s, nullptr) == SQLITE_OK) {
        int rc = sqlite3_step(s);
        verdict = rc == SQLITE_ROW ? reinterpret_cast<const char*>(sqlite3_column_text(s, 0))
                                   : sqlite3_errmsg(db);
      } else {
        verdict = sqlite3_errmsg(db);
      }
      sqlite3_finalize(s);
      if (verdict != "ok")
        return refuse(path + ": damaged database (" + verdict + ")" + Untouched(path));
    }
    store->schema_version_ = fresh ? 0 : static_cast<int>(*version);
    sqlite3_db_config(db, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, 0, nullptr);
  }

  if (read_only) {
    if (store->schema_version_ < kSchemaVersion) {
      return MakeError(path + ": schema " + std::to_string(store->schema_version_) +
                       " is older than this binary's " + std::to_string(kSchemaVersion) +
                       "; start evo-master on it once to migrate it");
    }
    if (Status s = store->Exec("PRAGMA query_only = 1"); !s.ok()) return s.error();
    return store;
  }

  // 4. Ours (or new): WAL so that readers never block the writer; synchronous=FULL so that a
  //    commit, after which results are acknowledged, survives a power cut (group commit pays
  //    one fsync per many results).
  for (const char* pragma :
       {"PRAGMA journal_mode = WAL", "PRAGMA synchronous = FULL", "PRAGMA foreign_keys = OFF"}) {
    if (Status s = store->Exec(pragma); !s.ok()) return s.error();
  }
  if (Status s = store->Migrate(); !s.ok()) return s.error();
  return store;
}

Status Store::Migrate() {
  if (schema_version_ == kSchemaVersion) return Status::Ok();
  const int from = schema_version_;
  if (Status s = Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  for (int v = from; v < kSchemaVersion; ++v) {
    if (Status s = Exec(kMigrations[v]); !s.ok()) {
      IgnoreError(Exec("ROLLBACK"), "the migration's own error is the one to report");
      return MakeError(s.error().message + " (migrating schema " + std::to_string(v) + " to " +
                       std::to_string(v + 1) + ")");
    }
  }
  std::string pragmas = "PRAGMA application_id = " + std::to_string(kApplicationId) +
                        "; PRAGMA user_version = " + std::to_string(kSchemaVersion) + ";";
  if (Status s = Exec(pragmas.c_str()); !s.ok()) {
    IgnoreError(Exec("ROLLBACK"), "the pragmas' own error is the one to report");
    return s;
  }
  in_transaction_ = true;
  if (from > 0) {
    if (Status s =
            AddEvent(std::nullopt, "migrate",
                     "schema " + std::to_string(from) + " -> " + std::to_string(kSchemaVersion));
        !s.ok()) {
      Rollback();
      return s;
    }
  }
  if (Status s = Commit(); !s.ok()) return s;
  schema_version_ = kSchemaVersion;
  return Status::Ok();
}

Status Store::Begin() {
  if (mode_ != Mode::kReadWrite) return MakeError(path_ + ": opened read-only");
  if (in_transaction_) return MakeError(path_ + ": transaction already open");
  // IMMEDIATE: take the write lock now, not half-way through the batch.
  if (Status s = Exec("BEGIN IMMEDIATE"); !s.ok()) return s;
  in_transaction_ = true;
  return Status::Ok();
}

Status Store::Commit() {
  if (!in_transaction_) return MakeError(path_ + ": no transaction to commit");
  Status s = Exec("COMMIT");
  if (!s.ok()) {
    Rollback();
    return s;
  }
  in_transaction_ = false;
  return Status::Ok();
}

void Store::Rollback() {
  if (!in_transaction_) return;
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  in_transaction_ = false;
}

Result<int64_t> Store::AddRun(const RunRecord& r) {
  SIMLOID_PREPARE(q,
                  "INSERT INTO runs(name, setup_text, setup_hash, seed, state, generation, "
                  "evaluations, duplicates, stale, created_at, finished_at, stop_reason, "
                  "best_fitness, mean_fitness, evals_per_second, algorithm, sigma, restarts) "
                  "VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  q.Text(r.name)
      .Text(r.setup_text)
      .Text(r.setup_hash)
      .Int(AsInt(r.seed))
      .Text(StateName(r.state))
      .Int(AsInt(r.generation))
      .Int(AsInt(r.evaluations))
      .Int(AsInt(r.duplicates))
      .Int(AsInt(r.stale))
      .Real(r.created_at)
      .Real(r.finished_at)
      .Text(r.stop_reason)
      .Real(r.best_fitness)
      .Real(r.mean_fitness)
      .Real(r.evals_per_second)
      .Text(r.algorithm)
      .Real(r.sigma)
      .Int(r.restarts);
  if (q.Step() != SQLITE_DONE) return SqlError("add run");
  return static_cast<int64_t>(sqlite3_last_insert_rowid(db_));
}

Status Store::UpdateRun(const RunRecord& r) {
  SIMLOID_PREPARE(q,
                  "UPDATE runs SET state=?, generation=?, evaluations=?, duplicates=?, "
                  "stale=?, finished_at=?, stop_reason=?, best_fitness=?, mean_fitness=?, "
                  "evals_per_second=?, sigma=?, restarts=?, error=? WHERE id=?");
  q.Text(StateName(r.state))
      .Int(AsInt(r.generation))
      .Int(AsInt(r.evaluations))
      .Int(AsInt(r.duplicates))
      .Int(AsInt(r.stale))
      .Real(r.finished_at)
      .Text(r.stop_reason)
      .Real(r.best_fitness)
      .Real(r.mean_fitness)
      .Real(r.evals_per_second)
      .Real(r.sigma)
      .Int(r.restarts)
      .Text(r.error)
      .Int(r.id);
  if (q.Step() != SQLITE_DONE) return SqlError("update run");
  return Status::Ok();
}

Status Store::UpdateRunSetup(int64_t run, const std::string& setup_text,
                             const std::string& setup_hash) {
  SIMLOID_PREPARE(q, "UPDATE runs SET setup_text=?, setup_hash=? WHERE id=?");
  q.Text(setup_text).Text(setup_hash).Int(run);
  if (q.Step() != SQLITE_DONE) return SqlError("update run setup");
  return Status::Ok();
}

Status Store::PutGeneration(int64_t run, const GenerationRecord& g) {
  SIMLOID_PREPARE(q,
                  "INSERT OR REPLACE INTO generations(run_id, generation, state, best, mean, "
                  "min, best_index, evaluations, started_at, finished_at, optimizer_state, "
                  "sigma) VALUES(?,?,?,?,?,?,?,?,?,?,?,?)");
  q.Int(run)
      .Int(AsInt(g.generation))
      .Text(StateName(g.state))
      .Real(g.best)
      .Real(g.mean)
      .Real(g.min);
  if (g.best_index)
    q.Int(*g.best_index);
  else
    q.Null();
  q.Int(AsInt(g.evaluations)).Real(g.started_at).Real(g.finished_at);
  if (g.optimizer_state.empty())
    q.Null();
  else
    q.Blob(g.optimizer_state);
  q.Real(g.sigma);
  if (q.Step() != SQLITE_DONE) return SqlError("write generation");
  return Status::Ok();
}

Status Store::InsertIndividual(int64_t run, uint64_t generation, const IndividualRecord& i) {
  SIMLOID_PREPARE(q,
                  "INSERT INTO individuals(run_id, generation, idx, genome, status, fitness, "
                  "origin, parent_a, parent_b, mutated, episode_seed, attempts, worker, "
                  "build_id, abort_reason, steps, sim_seconds, wall_seconds, finished_at) "
                  "VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  const std::string blob = EncodeGenome(i.genome);
  q.Int(run)
      .Int(AsInt(generation))
      .Int(i.index)
      .Blob(blob)
      .Text(StateName(i.status))
      .Real(i.fitness)
      .Text(i.origin);
  if (i.parent_a >= 0)
    q.Int(i.parent_a);
  else
    q.Null();
  if (i.parent_b >= 0)
    q.Int(i.parent_b);
  else
    q.Null();
  q.Int(i.mutated)
      .Int(AsInt(i.episode_seed))
      .Int(i.attempts)
      .OptText(i.worker)
      .OptText(i.build_id)
      .OptText(i.abort_reason)
      .Int(AsInt(i.steps))
      .Real(i.sim_seconds)
      .Real(i.wall_seconds)
      .Real(i.finished_at);
  if (q.Step() != SQLITE_DONE) return SqlError("insert individual");
  return Status::Ok();
}

Status Store::UpdateIndividualResult(int64_t run, uint64_t generation, const IndividualRecord& i) {
  SIMLOID_PREPARE(q,
                  "UPDATE individuals SET status=?, fitness=?, attempts=?, worker=?, "
                  "build_id=?, abort_reason=?, steps=?, sim_seconds=?, wall_seconds=?, "
                  "finished_at=?, episode_fitness=? WHERE run_id=? AND generation=? AND idx=?");
  q.Text(StateName(i.status))
      .Real(i.fitness)
      .Int(i.attempts)
      .OptText(i.worker)
      .OptText(i.build_id)
      .OptText(i.abort_reason)
      .Int(AsInt(i.steps))
      .Real(i.sim_seconds)
      .Real(i.wall_seconds)
      .Real(i.finished_at);
  const std::string episodes = EncodeGenome(i.episode_fitness);
  if (i.episode_fitness.empty())
    q.Null();
  else
    q.Blob(episodes);
  q.Int(run).Int(AsInt(generation)).Int(i.index);
  if (q.Step() != SQLITE_DONE) return SqlError("record result");
  if (sqlite3_changes(db_) != 1) return MakeError(path_ + ": result for a missing individual");
  return Status::Ok();
}

Status Store::UpdateAttempts(int64_t run, uint64_t generation, uint32_t index, uint32_t attempts) {
  SIMLOID_PREPARE(q, "UPDATE individuals SET attempts=? WHERE run_id=? AND generation=? AND idx=?");
  q.Int(attempts).Int(run).Int(AsInt(generation)).Int(index);
  if (q.Step() != SQLITE_DONE) return SqlError("record attempts");
  return Status::Ok();
}

Status Store::PutWorker(const WorkerRecord& w) {
  SIMLOID_PREPARE(q,
                  "INSERT INTO workers(name, host, pid, cores, build_id, first_seen, "
                  "last_seen, evaluations, evals_per_second, attached) "
                  "VALUES(?,?,?,?,?,?,?,?,?,?) ON CONFLICT(name) DO UPDATE SET "
                  "host=excluded.host, pid=excluded.pid, cores=excluded.cores, "
                  "build_id=excluded.build_id, last_seen=excluded.last_seen, "
                  "evaluations=excluded.evaluations, "
                  "evals_per_second=excluded.evals_per_second, attached=excluded.attached");
  q.Text(w.name)
      .Text(w.host)
      .Int(w.pid)
      .Int(w.cores)
      .Text(w.build_id)
      .Real(w.first_seen)
      .Real(w.last_seen)
      .Int(AsInt(w.evaluations))
      .Real(w.evals_per_second)
      .Int(w.attached);
  if (q.Step() != SQLITE_DONE) return SqlError("write worker");
  return Status::Ok();
}

Status Store::AddEvent(std::optional<int64_t> run, const std::string& kind,
                       const std::string& detail) {
  SIMLOID_PREPARE(q, "INSERT INTO events(time, run_id, kind, detail) VALUES(?,?,?,?)");
  q.Real(UnixNow());
  if (run)
    q.Int(*run);
  else
    q.Null();
  q.Text(kind).Text(detail);
  if (q.Step() != SQLITE_DONE) return SqlError("add event");
  return Status::Ok();
}

Status Store::SetMeta(const std::string& key, const std::string& value) {
  SIMLOID_PREPARE(q, "INSERT OR REPLACE INTO meta(key, value) VALUES(?,?)");
  q.Text(key).Text(value);
  if (q.Step() != SQLITE_DONE) return SqlError("write meta");
  return Status::Ok();
}

Status Store::PutFile(const std::string& sha256_hex, const std::string& content) {
  SIMLOID_PREPARE(q,
                  "INSERT OR IGNORE INTO files(hash, size, content, created_at) "
                  "VALUES(?,?,?,?)");
  q.Text(sha256_hex).Int(static_cast<int64_t>(content.size())).Blob(content).Real(UnixNow());
  if (q.Step() != SQLITE_DONE) return SqlError("write file " + sha256_hex);
  return Status::Ok();
}

Result<std::string> Store::File(const std::string& sha256_hex) {
  SIMLOID_PREPARE(q, "SELECT content FROM files WHERE hash=?");
  q.Text(sha256_hex);
  int rc = q.Step();
  if (rc == SQLITE_ROW) return q.ColBlobString(0);
  if (rc != SQLITE_DONE) return SqlError("read file " + sha256_hex);
  return MakeError(path_ + ": file sha256:" + sha256_hex + " is not in the database");
}

Result<std::optional<std::string>> Store::GetMeta(const std::string& key) {
  SIMLOID_PREPARE(q, "SELECT value FROM meta WHERE key=?");
  q.Text(key);
  int rc = q.Step();
  if (rc == SQLITE_ROW) return std::optional<std::string>(q.ColText(0));
  if (rc != SQLITE_DONE) return SqlError("read meta");
  return std::optional<std::string>();
}

#define SIMLOID_RUN_COLUMNS                                                                     \
  "id, name, setup_text, setup_hash, seed, state, generation, evaluations, duplicates, "        \
  "stale, created_at, finished_at, stop_reason, best_fitness, mean_fitness, evals_per_second, " \
  "algorithm, sigma, restarts, error, "                                                         \
  "(SELECT MAX(best) FROM generations g WHERE g.run_id = runs.id AND g.state = 'done')"

namespace {

// The stored name back to its enum; anything else means the file was not written by a store
// (the schema's CHECK constraints allow only these names), so it is an Error naming the column.
template <typename E, size_t N>
Result<E> ParseState(const std::string& text, const char* column, const E (&all)[N]) {
  for (E e : all)
    if (text == StateName(e)) return e;
  return MakeError(std::string(column) + ": unknown value '" + text + "'");
}
constexpr RunState kRunStates[] = {RunState::kRunning, RunState::kPaused, RunState::kStopped,
                                   RunState::kFinished};
constexpr GenerationState kGenerationStates[] = {GenerationState::kEvaluating,
                                                 GenerationState::kDone};
constexpr ItemStatus kItemStatuses[] = {ItemStatus::kPending, ItemStatus::kDone,
                                        ItemStatus::kFailed};

template <typename S>
Result<RunRecord> ReadRun(const S& q, const std::string& path) {
  auto state = ParseState(q.ColText(5), "runs.state", kRunStates);
  if (!state.ok()) return MakeError(path + ": " + state.error().message);
  RunRecord r;
  r.id = q.ColInt(0);
  r.name = q.ColText(1);
  r.setup_text = q.ColText(2);
  r.setup_hash = q.ColText(3);
  r.seed = AsUint(q.ColInt(4));
  r.state = *state;
  r.generation = AsUint(q.ColInt(6));
  r.evaluations = AsUint(q.ColInt(7));
  r.duplicates = AsUint(q.ColInt(8));
  r.stale = AsUint(q.ColInt(9));
  r.created_at = q.ColReal(10);
  r.finished_at = q.ColOptReal(11);
  r.stop_reason = q.ColText(12);
  r.best_fitness = q.ColOptReal(13);
  r.mean_fitness = q.ColOptReal(14);
  r.evals_per_second = q.ColReal(15);
  r.algorithm = q.ColText(16);
  r.sigma = q.ColOptReal(17);
  r.restarts = static_cast<uint32_t>(q.ColInt(18));
  r.error = q.ColText(19);
  r.best_so_far = q.ColOptReal(20);
  return r;
}
}  // namespace

Result<std::vector<RunRecord>> Store::Runs() {
  SIMLOID_PREPARE(q, "SELECT " SIMLOID_RUN_COLUMNS " FROM runs ORDER BY id");
  std::vector<RunRecord> runs;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    auto run = ReadRun(q, path_);
    if (!run.ok()) return run.error();
    runs.push_back(std::move(*run));
  }
  if (rc != SQLITE_DONE) return SqlError("read runs");
  return runs;
}

Result<RunRecord> Store::FindRun(const std::string& key) {
  if (const std::optional<int64_t> number = ParseRunNumber(key)) {
    SIMLOID_PREPARE(q, "SELECT " SIMLOID_RUN_COLUMNS " FROM runs WHERE id=?");
    q.Int(*number);
    if (q.Step() == SQLITE_ROW) return ReadRun(q, path_);
  }
  SIMLOID_PREPARE(q,
                  "SELECT " SIMLOID_RUN_COLUMNS " FROM runs WHERE name=? ORDER BY id DESC LIMIT 1");
  q.Text(key);
  int rc = q.Step();
  if (rc == SQLITE_ROW) return ReadRun(q, path_);
  if (rc != SQLITE_DONE) return SqlError("find run");
  return MakeError(path_ + ": no run named or numbered '" + key + "'");
}

Result<std::vector<IndividualRecord>> Store::Individuals(int64_t run, uint64_t generation) {
  SIMLOID_PREPARE(q,
                  "SELECT idx, genome, status, fitness, origin, parent_a, parent_b, mutated, "
                  "episode_seed, attempts, worker, build_id, abort_reason, steps, "
                  "sim_seconds, wall_seconds, finished_at, episode_fitness FROM individuals "
                  "WHERE run_id=? AND generation=? ORDER BY idx");
  q.Int(run).Int(AsInt(generation));
  std::vector<IndividualRecord> out;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    auto status = ParseState(q.ColText(2), "individuals.status", kItemStatuses);
    if (!status.ok()) return MakeError(path_ + ": " + status.error().message);
    IndividualRecord i;
    i.index = static_cast<uint32_t>(q.ColInt(0));
    i.genome = q.ColGenome(1);
    i.status = *status;
    i.fitness = q.ColOptReal(3);
    i.origin = q.ColText(4);
    i.parent_a = q.IsNull(5) ? -1 : static_cast<int32_t>(q.ColInt(5));
    i.parent_b = q.IsNull(6) ? -1 : static_cast<int32_t>(q.ColInt(6));
    i.mutated = q.ColInt(7) != 0;
    i.episode_seed = AsUint(q.ColInt(8));
    i.attempts = static_cast<uint32_t>(q.ColInt(9));
    i.worker = q.ColText(10);
    i.build_id = q.ColText(11);
    i.abort_reason = q.ColText(12);
    i.steps = AsUint(q.ColInt(13));
    i.sim_seconds = q.ColReal(14);
    i.wall_seconds = q.ColReal(15);
    i.finished_at = q.ColOptReal(16);
    if (!q.IsNull(17)) i.episode_fitness = q.ColGenome(17);
    out.push_back(std::move(i));
  }
  if (rc != SQLITE_DONE) return SqlError("read individuals");
  return out;
}

Result<std::vector<GenerationRecord>> Store::Generations(int64_t run) {
  SIMLOID_PREPARE(q,
                  "SELECT generation, state, best, mean, min, best_index, evaluations, "
                  "started_at, finished_at, sigma FROM generations WHERE run_id=? "
                  "ORDER BY generation");
  q.Int(run);
  std::vector<GenerationRecord> out;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    auto state = ParseState(q.ColText(1), "generations.state", kGenerationStates);
    if (!state.ok()) return MakeError(path_ + ": " + state.error().message);
    GenerationRecord g;
    g.generation = AsUint(q.ColInt(0));
    g.state = *state;
    g.best = q.ColOptReal(2);
    g.mean = q.ColOptReal(3);
    g.min = q.ColOptReal(4);
    if (!q.IsNull(5)) g.best_index = static_cast<uint32_t>(q.ColInt(5));
    g.evaluations = AsUint(q.ColInt(6));
    g.started_at = q.ColReal(7);
    g.finished_at = q.ColOptReal(8);
    g.sigma = q.ColOptReal(9);
    out.push_back(std::move(g));
  }
  if (rc != SQLITE_DONE) return SqlError("read generations");
  return out;
}

Result<std::string> Store::OptimizerState(int64_t run, uint64_t generation) {
  SIMLOID_PREPARE(q, "SELECT optimizer_state FROM generations WHERE run_id=? AND generation=?");
  q.Int(run).Int(AsInt(generation));
  const int rc = q.Step();
  if (rc == SQLITE_DONE)
    return MakeError(path_ + ": run " + std::to_string(run) + " has no generation " +
                     std::to_string(generation));
  if (rc != SQLITE_ROW) return SqlError("read optimizer state");
  if (q.IsNull(0)) return std::string();
  const void* b = q.ColBlob(0);
  return std::string(static_cast<const char*>(b), static_cast<size_t>(q.ColBytes(0)));
}

Result<std::optional<BestRecord>> Store::Best(int64_t run) {
  SIMLOID_PREPARE(q,
                  "SELECT g.generation, g.best_index, g.best, i.genome, i.episode_seed "
                  "FROM generations g "
                  "JOIN individuals i ON i.run_id = g.run_id AND i.generation = g.generation "
                  "AND i.idx = g.best_index WHERE g.run_id=? AND g.state='done' AND "
                  "g.best IS NOT NULL ORDER BY g.best DESC, g.generation ASC LIMIT 1");
  q.Int(run);
  int rc = q.Step();
  if (rc == SQLITE_ROW) {
    BestRecord b;
    b.generation = AsUint(q.ColInt(0));
    b.index = static_cast<uint32_t>(q.ColInt(1));
    b.fitness = q.ColReal(2);
    b.genome = q.ColGenome(3);
    b.episode_seed = AsUint(q.ColInt(4));
    return std::optional<BestRecord>(std::move(b));
  }
  if (rc != SQLITE_DONE) return SqlError("read best");
  return std::optional<BestRecord>();
}

Result<std::vector<WorkerRecord>> Store::Workers() {
  SIMLOID_PREPARE(q,
                  "SELECT name, host, pid, cores, build_id, first_seen, last_seen, "
                  "evaluations, evals_per_second, attached FROM workers ORDER BY name");
  std::vector<WorkerRecord> out;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    WorkerRecord w;
    w.name = q.ColText(0);
    w.host = q.ColText(1);
    w.pid = static_cast<uint32_t>(q.ColInt(2));
    w.cores = static_cast<uint32_t>(q.ColInt(3));
    w.build_id = q.ColText(4);
    w.first_seen = q.ColReal(5);
    w.last_seen = q.ColReal(6);
    w.evaluations = AsUint(q.ColInt(7));
    w.evals_per_second = q.ColReal(8);
    w.attached = q.ColInt(9) != 0;
    out.push_back(std::move(w));
  }
  if (rc != SQLITE_DONE) return SqlError("read workers");
  return out;
}

Result<std::vector<Store::Event>> Store::Events(std::optional<int64_t> run) {
  SIMLOID_PREPARE(q,
                  "SELECT id, time, run_id, kind, detail FROM events "
                  "WHERE ?1 IS NULL OR run_id = ?1 ORDER BY id");
  if (run)
    q.Int(*run);
  else
    q.Null();
  std::vector<Event> out;
  int rc;
  while ((rc = q.Step()) == SQLITE_ROW) {
    Event e;
    e.id = q.ColInt(0);
    e.time = q.ColReal(1);
    if (!q.IsNull(2)) e.run = q.ColInt(2);
    e.kind = q.ColText(3);
    e.detail = q.ColText(4);
    out.push_back(std::move(e));
  }
  if (rc != SQLITE_DONE) return SqlError("read events");
  return out;
}

}  // namespace simloid::store
