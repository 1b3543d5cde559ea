#pragma once
// The results store: one SQLite database per sweep directory (default DIR/sweep.sqlite),
// one row per finished run (schema in docs/sweeps.md). WAL journal, synchronous = FULL and
// one transaction per run, so a run is either stored completely or not at all and an
// interrupted sweep (Ctrl-C, kill -9, power loss) keeps every run it committed.
#include "vibrobed/analysis/run_record.hpp"

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;

namespace vibrobed {

/// A numeric column of the runs table, copied from the summary (same name and unit as in
/// docs/FORMATS.md; NULL where the value is unknown).
struct StoreColumn {
    const char* name;
    std::optional<double> (*value)(const Summary&);
};

/// The numeric columns, in table order: delta_h, delta_h_error, h_cm_phase0, h_cm_mean,
/// A0_omega, alpha, X, sigma, max_overlap_over_d, wall_seconds.
extern const std::array<StoreColumn, 10> store_columns;

class ResultsStore {
  public:
    enum class Mode { create, read_only };

    /// Opens (and with Mode::create, creates) the store. Throws InputError if the file
    /// cannot be opened or is not a vibrobed store.
    explicit ResultsStore(const std::string& path, Mode mode = Mode::create);
    ~ResultsStore();
    ResultsStore(const ResultsStore&) = delete;
    ResultsStore& operator=(const ResultsStore&) = delete;

    [[nodiscard]] const std::string& path() const { return path_; }

    /// Ids of every stored run.
    [[nodiscard]] std::set<std::string> run_ids() const;
    [[nodiscard]] bool contains(const std::string& run_id) const;
    [[nodiscard]] std::size_t size() const;

    /// Stores a finished run in one transaction (source: "pool", "resume" or "collect").
    /// Returns false, changing nothing, if the run id is already stored.
    bool insert(const RunRecord& record, std::string_view source);

    /// Records (replacing) a failed run in the failures table; a later success clears it.
    /// build: the identity of the build that ran it (checkpoint_build_identity() as JSON
    /// text).
    void record_failure(const std::string& run_id, const std::string& engine,
                        const std::string& params_json, const std::string& kind,
                        const std::string& message, const std::string& build);

    /// The failures table, by run id (build "" for rows a program recorded before the
    /// table had the column).
    [[nodiscard]] std::map<std::string, RunFailure> failures() const;

    /// One stored run (nullopt if absent).
    [[nodiscard]] std::optional<RunRecord> get(const std::string& run_id) const;

    /// Rows of numeric SQL expressions over the runs table (NULL -> nullopt), with an
    /// optional SQL WHERE condition (the user's --where: exactly one expression, read only),
    /// ordered by run_id. labels name the expressions in errors ("--x"); fixed_condition is
    /// a condition of the caller's own, ANDed with where. Throws InputError for bad SQL,
    /// naming the option it came from.
    [[nodiscard]] std::vector<std::vector<std::optional<double>>>
    select_numbers(const std::vector<std::string>& expressions, const std::string& where,
                   const std::vector<std::string>& labels = {},
                   const std::string& fixed_condition = "") const;

  private:
    void exec(const char* sql) const;
    [[nodiscard]] bool has_failure_build_column() const;
    std::string path_;
    sqlite3* db_ = nullptr;
};

} // namespace vibrobed
