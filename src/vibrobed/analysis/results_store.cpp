#include "vibrobed/analysis/results_store.hpp"

#include "vibrobed/core/error.hpp"

#include <fmt/format.h>
#include <sqlite3.h>
#include <thread>
#include <chrono>
#include <memory>
#include <stdexcept>

namespace vibrobed {

const std::array<StoreColumn, 10> store_columns = {{
    {"delta_h", [](const Summary& s) -> std::optional<double> { return s.observables.delta_h; }},
    {"delta_h_error", [](const Summary& s) { return s.observables.delta_h_error; }},
    {"h_cm_phase0",
     [](const Summary& s) -> std::optional<double> { return s.observables.h_cm_phase0; }},
    {"h_cm_mean", [](const Summary& s) -> std::optional<double> { return s.observables.h_cm_mean; }},
    {"A0_omega", [](const Summary& s) -> std::optional<double> { return s.observables.A0_omega; }},
    {"alpha", [](const Summary& s) -> std::optional<double> { return s.observables.alpha; }},
    {"X", [](const Summary& s) -> std::optional<double> { return s.observables.X; }},
    {"sigma", [](const Summary& s) { return s.observables.sigma; }},
    {"max_overlap_over_d",
     [](const Summary& s) -> std::optional<double> { return s.observables.max_overlap_over_d; }},
    {"wall_seconds", [](const Summary& s) -> std::optional<double> { return s.wall_seconds; }},
}};

namespace {

constexpr int schema_version = 1;

constexpr const char* schema_sql = R"SQL(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
  run_id TEXT PRIMARY KEY,
  engine TEXT NOT NULL,
  version TEXT NOT NULL,
  point_index INTEGER NOT NULL,
  params_json TEXT NOT NULL,
  scenario_json TEXT NOT NULL,
  summary_json TEXT NOT NULL,
  profile_csv TEXT NOT NULL,
  timeseries_csv TEXT NOT NULL,
  delta_h REAL, delta_h_error REAL, h_cm_phase0 REAL, h_cm_mean REAL, A0_omega REAL,
  alpha REAL, X REAL, sigma REAL, max_overlap_over_d REAL, wall_seconds REAL,
  started_at TEXT NOT NULL,
  finished_at TEXT NOT NULL,
  stored_at TEXT NOT NULL,
  source TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS failures (
  run_id TEXT PRIMARY KEY,
  engine TEXT NOT NULL,
  params_json TEXT NOT NULL,
  kind TEXT NOT NULL,
  message TEXT NOT NULL,
  failed_at TEXT NOT NULL,
  build TEXT NOT NULL DEFAULT ''
);
)SQL";

/// The failures table's build column, added to a store created before it existed (old
/// programs ignore it; their rows get '' and are never taken for this build's).
constexpr const char* add_failure_build_column_sql =
    "ALTER TABLE failures ADD COLUMN build TEXT NOT NULL DEFAULT ''";

/// A prepared statement, finalized on scope exit.
class Statement {
  public:
    Statement(sqlite3* db, const std::string& sql) : db_(db) {
        if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, nullptr) != SQLITE_OK)
            throw InputError(fmt::format("results store: {} (in: {})", sqlite3_errmsg(db), sql));
    }
    ~Statement() { sqlite3_finalize(s_); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;
    void bind(int i, const std::string& v) {
        sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    }
    void bind(int i, std::int64_t v) { sqlite3_bind_int64(s_, i, v); }
    void bind_number(int i, const std::optional<double>& v) {
        if (v) sqlite3_bind_double(s_, i, *v);
        else sqlite3_bind_null(s_, i);
    }
    /// SQLITE_ROW or SQLITE_DONE; throws otherwise.
    int step() {
        const int rc = sqlite3_step(s_);
        if (rc != SQLITE_ROW && rc != SQLITE_DONE)
            throw std::runtime_error(fmt::format("results store: {}", sqlite3_errmsg(db_)));
        return rc;
    }
    [[nodiscard]] std::string text(int col) const {
        const auto* p = sqlite3_column_text(s_, col);
        return p ? std::string(reinterpret_cast<const char*>(p),
                               static_cast<std::size_t>(sqlite3_column_bytes(s_, col)))
                 : std::string();
    }
    [[nodiscard]] std::optional<double> number(int col) const {
        if (sqlite3_column_type(s_, col) == SQLITE_NULL) return std::nullopt;
        return sqlite3_column_double(s_, col);
    }
    [[nodiscard]] std::int64_t integer(int col) const { return sqlite3_column_int64(s_, col); }

  private:
    sqlite3* db_;
    sqlite3_stmt* s_ = nullptr;
};

} // namespace

ResultsStore::ResultsStore(const std::string& path, Mode mode) : path_(path) {
    const int flags = mode == Mode::create ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE
                                           : SQLITE_OPEN_READONLY;
    if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
        const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
        sqlite3_close(db_);
        db_ = nullptr;
        throw InputError(fmt::format("{}: cannot open the results store ({})", path, msg));
    }
    // Other processes (collect, a second sweep) may hold the write lock briefly.
    sqlite3_busy_timeout(db_, 30000);
    try {
        if (mode == Mode::create) {
            // A database that holds tables but is no vibrobed store (another program's) is
            // refused before anything in it is changed (journal mode, tables).
            {
                Statement tables(db_, "SELECT count(*) FROM sqlite_master WHERE type = 'table'");
                const bool empty = tables.step() != SQLITE_ROW || tables.text(0) == "0";
                if (!empty) {
                    Statement meta(db_, "SELECT count(*) FROM sqlite_master WHERE type = 'table' "
                                        "AND name = 'meta'");
                    if (meta.step() != SQLITE_ROW || meta.text(0) != "1")
                        throw InputError(fmt::format(
                            "{}: not a vibrobed results store (an SQLite database of another "
                            "program's tables); nothing in it was changed",
                            path));
                }
            }
            // Two processes creating one store at once (two sweeps on one directory) can get
            // SQLITE_BUSY without the busy handler: SQLite returns it at once where waiting
            // could deadlock (switching to WAL, upgrading a read lock). Then the set-up is
            // retried after a short, growing pause; it is idempotent.
            for (int attempt = 0;; ++attempt) {
                try {
                    // WAL: readers never block the writer; FULL: a committed run survives
                    // power loss.
                    exec("PRAGMA journal_mode=WAL");
                    exec("PRAGMA synchronous=FULL");
                    exec("BEGIN IMMEDIATE");
                    exec(schema_sql);
                    // Stores made before failures recorded the build that failed them.
                    if (!has_failure_build_column()) exec(add_failure_build_column_sql);
                    exec(fmt::format("INSERT OR IGNORE INTO meta(key, value) VALUES "
                                     "('schema_version', '{}'), ('created_at', "
                                     "strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))",
                                     schema_version)
                             .c_str());
                    exec("COMMIT");
                    break;
                } catch (const std::exception&) {
                    const int code = sqlite3_errcode(db_) & 0xff;
                    if ((code != SQLITE_BUSY && code != SQLITE_LOCKED) || attempt >= 100) throw;
                    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
                    std::this_thread::sleep_for(std::chrono::milliseconds(5 + 5 * attempt));
                }
            }
        }
        Statement s(db_, "SELECT value FROM meta WHERE key = 'schema_version'");
        if (s.step() != SQLITE_ROW || s.text(0) != std::to_string(schema_version))
            throw InputError(fmt::format("{}: not a vibrobed results store of schema version {}",
                                         path, schema_version));
    } catch (const std::exception& e) {
        sqlite3_close(db_);
        db_ = nullptr;
        const std::string what = e.what();
        // Every message names the file (a damaged one fails in the first statement).
        throw InputError(what.starts_with(path) ? what
                                                : fmt::format("{}: not a usable results store ({})",
                                                              path, what));
    }
}

ResultsStore::~ResultsStore() { sqlite3_close(db_); }

void ResultsStore::exec(const char* sql) const {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
        const std::string msg = err ? err : sqlite3_errmsg(db_);
        sqlite3_free(err);
        throw std::runtime_error(fmt::format("{}: {}", path_, msg));
    }
}

std::set<std::string> ResultsStore::run_ids() const {
    std::set<std::string> out;
    Statement s(db_, "SELECT run_id FROM runs");
    while (s.step() == SQLITE_ROW) out.insert(s.text(0));
    return out;
}

bool ResultsStore::contains(const std::string& run_id) const {
    Statement s(db_, "SELECT 1 FROM runs WHERE run_id = ?1");
    s.bind(1, run_id);
    return s.step() == SQLITE_ROW;
}

std::size_t ResultsStore::size() const {
    Statement s(db_, "SELECT count(*) FROM runs");
    s.step();
    return static_cast<std::size_t>(s.integer(0));
}

bool ResultsStore::insert(const RunRecord& r, std::string_view source) {
    exec("BEGIN IMMEDIATE");
    try {
        std::string cols = "run_id, engine, version, point_index, params_json, scenario_json, "
                           "summary_json, profile_csv, timeseries_csv";
        std::string qs = "?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9";
        int k = 10;
        for (const auto& c : store_columns) {
            cols += fmt::format(", {}", c.name);
            qs += fmt::format(", ?{}", k++);
        }
        cols += ", started_at, finished_at, stored_at, source";
        qs += fmt::format(", ?{}, ?{}, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?{}", k, k + 1, k + 2);
        Statement s(db_, fmt::format("INSERT OR IGNORE INTO runs ({}) VALUES ({})", cols, qs));
        s.bind(1, r.run_id);
        s.bind(2, r.engine);
        s.bind(3, r.version);
        s.bind(4, r.point_index);
        s.bind(5, r.params.dump());
        s.bind(6, r.scenario.dump());
        s.bind(7, summary_to_json(r.summary).dump());
        s.bind(8, r.profile_csv);
        s.bind(9, r.timeseries_csv);
        k = 10;
        for (const auto& c : store_columns) s.bind_number(k++, c.value(r.summary));
        s.bind(k, r.started_at);
        s.bind(k + 1, r.finished_at);
        s.bind(k + 2, std::string(source));
        s.step();
        const bool added = sqlite3_changes(db_) > 0;
        Statement d(db_, "DELETE FROM failures WHERE run_id = ?1");
        d.bind(1, r.run_id);
        d.step();
        exec("COMMIT");
        return added;
    } catch (...) {
        sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
    }
}

void ResultsStore::record_failure(const std::string& run_id, const std::string& engine,
                                  const std::string& params_json, const std::string& kind,
                                  const std::string& message, const std::string& build) {
    Statement s(db_, "INSERT OR REPLACE INTO failures (run_id, engine, params_json, kind, message, "
                     "failed_at, build) VALUES (?1, ?2, ?3, ?4, ?5, "
                     "strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?6)");
    s.bind(1, run_id);
    s.bind(2, engine);
    s.bind(3, params_json);
    s.bind(4, kind);
    s.bind(5, message);
    s.bind(6, build);
    s.step();
}

bool ResultsStore::has_failure_build_column() const {
    Statement s(db_, "SELECT count(*) FROM pragma_table_info('failures') WHERE name = 'build'");
    return s.step() == SQLITE_ROW && s.text(0) != "0";
}

std::map<std::string, RunFailure> ResultsStore::failures() const {
    std::map<std::string, RunFailure> out;
    const bool with_build = has_failure_build_column();
    Statement s(db_, with_build ? "SELECT run_id, kind, message, build FROM failures"
                                : "SELECT run_id, kind, message, '' FROM failures");
    while (s.step() == SQLITE_ROW) out[s.text(0)] = RunFailure{s.text(1), s.text(2), s.text(3)};
    return out;
}

std::optional<RunRecord> ResultsStore::get(const std::string& run_id) const {
    Statement s(db_, "SELECT run_id, engine, version, point_index, params_json, scenario_json, "
                     "summary_json, profile_csv, timeseries_csv, started_at, finished_at "
                     "FROM runs WHERE run_id = ?1");
    s.bind(1, run_id);
    if (s.step() != SQLITE_ROW) return std::nullopt;
    RunRecord r;
    r.run_id = s.text(0);
    r.engine = s.text(1);
    r.version = s.text(2);
    r.point_index = s.integer(3);
    r.params = nlohmann::json::parse(s.text(4));
    r.scenario = nlohmann::json::parse(s.text(5));
    try {
        r.summary = summary_from_json(nlohmann::json::parse(s.text(6)));
    } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("{}: run {}: summary_json is not valid JSON ({})", path_,
                                     run_id, e.what()));
    }
    r.profile_csv = s.text(7);
    r.timeseries_csv = s.text(8);
    r.started_at = s.text(9);
    r.finished_at = s.text(10);
    return r;
}

namespace {

/// Prepares sql, which must be exactly one statement (a second one, e.g. after a ';' in a
/// --where text, is refused, never executed). Returns nullptr and sets error on failure.
sqlite3_stmt* prepare_one(sqlite3* db, const std::string& sql, std::string& error) {
    sqlite3_stmt* st = nullptr;
    const char* tail = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), static_cast<int>(sql.size()), &st, &tail) !=
        SQLITE_OK) {
        error = sqlite3_errmsg(db);
        sqlite3_finalize(st);
        return nullptr;
    }
    if (!st) {
        error = "empty";
        return nullptr;
    }
    const std::string rest(tail ? tail : "");
    if (rest.find_first_not_of(" \t\r\n") != std::string::npos) {
        sqlite3_finalize(st);
        error = "must be one SQL expression (a second statement follows it)";
        return nullptr;
    }
    if (!sqlite3_stmt_readonly(st)) {
        sqlite3_finalize(st);
        error = "must only read the store";
        return nullptr;
    }
    return st;
}

} // namespace

std::vector<std::vector<std::optional<double>>>
ResultsStore::select_numbers(const std::vector<std::string>& expressions, const std::string& where,
                             const std::vector<std::string>& labels,
                             const std::string& fixed_condition) const {
    // Each piece is checked on its own first, so that an error names the option it came
    // from (--x, --y, --where) and a --where holding more than one expression is refused.
    std::string error;
    for (std::size_t k = 0; k < expressions.size(); ++k) {
        if (sqlite3_stmt* st =
                prepare_one(db_, "SELECT (" + expressions[k] + ") FROM runs", error)) {
            sqlite3_finalize(st);
            continue;
        }
        const std::string label =
            k < labels.size() ? labels[k] : fmt::format("expression {}", k + 1);
        throw InputError(fmt::format("{} \"{}\": {}", label, expressions[k], error));
    }
    if (!where.empty()) {
        if (sqlite3_stmt* st = prepare_one(db_, "SELECT 1 FROM runs WHERE (" + where + ")", error))
            sqlite3_finalize(st);
        else
            throw InputError(fmt::format("--where \"{}\": {}", where, error));
    }
    std::string cols;
    for (const auto& e : expressions) cols += (cols.empty() ? "(" : ", (") + e + ")";
    std::string sql = fmt::format("SELECT {} FROM runs", cols);
    std::string cond = fixed_condition;
    if (!where.empty())
        cond = cond.empty() ? "(" + where + ")" : "(" + cond + ") AND (" + where + ")";
    if (!cond.empty()) sql += " WHERE " + cond;
    sql += " ORDER BY run_id";
    sqlite3_stmt* st = prepare_one(db_, sql, error);
    if (!st) throw InputError(fmt::format("results store query: {} (in: {})", error, sql));
    std::vector<std::vector<std::optional<double>>> rows;
    while (true) {
        const int rc = sqlite3_step(st);
        if (rc == SQLITE_DONE) break;
        if (rc != SQLITE_ROW) {
            const std::string msg = sqlite3_errmsg(db_);
            sqlite3_finalize(st);
            throw InputError(fmt::format("results store query failed: {}", msg));
        }
        std::vector<std::optional<double>> row;
        for (std::size_t c = 0; c < expressions.size(); ++c) {
            const int col = static_cast<int>(c);
            const int type = sqlite3_column_type(st, col);
            if (type == SQLITE_TEXT || type == SQLITE_BLOB) {
                // Text is not a number (SQLite would read "md" as 0.0).
                const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(st, col));
                const std::string value = text ? text : "";
                sqlite3_finalize(st);
                const std::string label =
                    c < labels.size() ? labels[c] : fmt::format("expression {}", c + 1);
                throw InputError(fmt::format("{}: a stored run has text there (\"{}\"), not a "
                                             "number",
                                             label, value.substr(0, 40)));
            }
            if (type == SQLITE_NULL)
                row.emplace_back();
            else
                row.emplace_back(sqlite3_column_double(st, col));
        }
        rows.push_back(std::move(row));
    }
    sqlite3_finalize(st);
    return rows;
}

} // namespace vibrobed
