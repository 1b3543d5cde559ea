#pragma once
// `vibrobed fit`: power-law fits (fit.hpp) of observables read from a sweep's results store,
// shared by the CLI and the Python binding (docs/sweeps.md, "Fits").
//
// Points without a known error. A run's error is unknown when it measured fewer cycles than
// block averaging needs (observe/block_average.hpp: null in summary.json and in the store);
// stores written before errors could be unknown hold 0 there instead. In a weighted fit such
// rows (error NULL or <= 0) are left out and counted in skipped_rows_without_error; if no
// row has a usable error, the fit is unweighted (every point weight 1, errors scaled by the
// scatter, as with y_error = "none") and says so.
#include "vibrobed/analysis/fit.hpp"

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vibrobed {

/// The SQL expression of a quantity named in a store: a column as it is; otherwise a name of
/// letters, digits, _ and . read as a summary.json field (dotted path: "derived.amplitude"),
/// else as a key the sweep varied or set as written in its file (params_json:
/// "drive.acceleration"), else as a key of the resolved scenario ("particles.count"); none
/// for any other text.
[[nodiscard]] std::optional<std::string> store_quantity_sql(const std::string& name);

/// The SI unit of a quantity a store can be asked for (summary.json fields as docs/FORMATS.md
/// lists them, derived parameters, scenario keys as docs/scenario.md lists them): "m",
/// "m/s", "1" for dimensionless ones and counts; none for a name it does not know (an SQL
/// expression).
[[nodiscard]] std::optional<std::string> quantity_unit(const std::string& name);

/// The SI unit of the prefactor C of y = C x^a (x2 given: y = C x^a x2^b): y's unit over
/// x's (and x2's) to the fitted powers, e.g. "m (m/s)^-a"; a dimensionless x adds nothing.
/// None when one of the three has no known unit.
[[nodiscard]] std::optional<std::string> prefactor_unit(const std::string& y, const std::string& x,
                                                        const std::optional<std::string>& x2 = std::nullopt);

/// An axis label: the name and its unit in brackets ("delta_h [m]"), the bare name for a
/// dimensionless quantity or one of unknown unit.
[[nodiscard]] std::string quantity_label(const std::string& name);

struct StoreFitRequest {
    /// The sweep directory (its store is DIR/sweep.sqlite unless store is given).
    std::string dir;
    std::string store;
    /// Quantities: store columns, summary.json fields (dotted paths such as
    /// "derived.amplitude") or scenario keys (store_quantity_sql).
    std::string x = "A0_omega";
    std::string y = "delta_h";
    /// The second variable of the collapse fit y = C x^a x2^b.
    std::string x2 = "X";
    /// The error of y: empty = "<y>_error" where the runs have it; "none" = unweighted.
    std::string y_error;
    /// SQL condition on the runs table (docs/sweeps.md).
    std::string where;
    bool collapse = false;
};

struct StoreFit {
    /// The store file read.
    std::string store;
    /// "y = C * x^a" or "y = C * x^a * x2^b".
    std::string model;
    /// The fitted parameters in display order (a, [b], C, ln C).
    std::vector<std::pair<std::string, FitParameter>> parameters;
    FitQuality quality;
    /// The error quantity used; empty for an unweighted fit.
    std::string y_error;
    /// Rows left out because x, y (or x2) is NULL.
    std::size_t skipped_rows_with_null = 0;
    /// Rows left out of a weighted fit because their error is unknown (NULL or <= 0).
    std::size_t skipped_rows_without_error = 0;
    /// true when an error was wanted (explicitly or by default: not "none") but no row had a
    /// usable one, so the fit is unweighted.
    bool unweighted_for_lack_of_errors = false;
    /// The `vibrobed fit --json` object (docs/sweeps.md).
    nlohmann::json json;
};

/// Fits the stored runs. Throws InputError for a missing store, bad quantity names or SQL,
/// and too few usable runs.
StoreFit fit_store(const StoreFitRequest& request);

} // namespace vibrobed
