#pragma once
// Shared pieces of the Python binding (docs/python.md): conversions between Python objects
// and JSON values, the Scenario wrapper, snapshots as numpy arrays, and how a C++ call runs
// with the GIL released while Ctrl-C still stops it.
#include "vibrobed/core/cancel.hpp"
#include "vibrobed/io/profile_table.hpp"
#include "vibrobed/io/run_config.hpp"
#include "vibrobed/io/scenario_document.hpp"
#include "vibrobed/observe/snapshot.hpp"

#include <chrono>
#include <exception>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <string>

namespace vibrobed::python {

namespace py = pybind11;

/// A Python value (None, bool, int, float, str, os.PathLike, list/tuple, dict with str keys,
/// numpy scalars) as JSON; TypeError for anything else.
nlohmann::json to_json(const py::handle& value);
/// A JSON value as Python (dict, list, str, int, float, bool, None).
py::object to_python(const nlohmann::json& value);

/// A profile (io/profile_table.hpp) as a dict of numpy arrays: h [m], rho [1/m],
/// h_over_hcm, rho_over_rho0, and the temperatures T, T_h, T_z [J], NaN where unknown (a
/// bin with fewer than two beads seen, T_h in 1D), as load_sweep marks unknown numbers.
py::dict profile_columns(const ProfileTable& t);

/// vibrobed.Scenario: a scenario document and its interpretation, kept valid: every change
/// is interpreted at once and undone if it is invalid (InputError -> ScenarioError).
class Scenario {
  public:
    explicit Scenario(ScenarioDocument doc);
    [[nodiscard]] const ScenarioDocument& document() const { return doc_; }
    [[nodiscard]] const RunConfig& config() const { return config_; }
    /// Sets each key; all or nothing.
    void set_all(const std::vector<std::pair<std::string, nlohmann::json>>& items);
    bool unset(const std::string& key);

  private:
    ScenarioDocument doc_;
    RunConfig config_;
};

/// A scenario argument: a Scenario, a path (str or os.PathLike) of a scenario file, or a dict.
Scenario scenario_from(const py::handle& value);

/// A snapshot of the bed (observe/snapshot.hpp) held by Python, in the scenario's dimension;
/// its arrays are views.
struct PySnapshot {
    AnySnapshot s;
    /// Calls f(const Snapshot<D>&) for the snapshot's dimension D.
    template <class F> decltype(auto) visit(F&& f) const { return std::visit(std::forward<F>(f), s); }
};

/// Lets C++ work run with the GIL released and still be stopped by Ctrl-C: the work calls
/// poll() now and then (from the thread that released the GIL); at most every 50 ms poll
/// reacquires the GIL, runs Python's signal handlers (PyErr_CheckSignals; KeyboardInterrupt
/// for SIGINT) and an optional callback (a progress function). A Python error there is kept
/// and the cancel token set, so the work stops with Cancelled at its next check; once the
/// GIL is held again, rethrow_pending() raises the kept error. No signal handler is
/// installed: Python's own stay in charge.
class Interruptible {
  public:
    /// GIL released. Never throws.
    void poll(const std::function<void()>& with_gil = {});
    /// The next poll() takes the GIL whatever the time (e.g. for a final progress call).
    void force_next() { last_ = {}; }
    [[nodiscard]] CancelToken& token() { return token_; }
    /// GIL held: raises the kept Python error, if any.
    void rethrow_pending();
    [[nodiscard]] bool has_pending() const { return pending_.has_value(); }

  private:
    CancelToken token_;
    std::optional<py::error_already_set> pending_;
    std::chrono::steady_clock::time_point last_{};
};

/// GIL held: runs work() in a worker thread with the GIL released while this thread polls
/// `interrupt` every 20 ms (Ctrl-C; with_gil, if given, through poll()), and returns once
/// work() has finished, with the exception it threw (null if none). The caller then calls
/// interrupt.rethrow_pending() (a Ctrl-C or a callback's error comes first) and rethrows it.
std::exception_ptr run_polling(Interruptible& interrupt, const std::function<void()>& work,
                               const std::function<void()>& with_gil = {});

void bind_scenario(py::module_& m);
void bind_run(py::module_& m);
void bind_engine(py::module_& m);
void bind_sweep(py::module_& m);

/// The read-only numpy view (N, Columns) of a vector of rows of Columns doubles (Vec<Dim>,
/// Spin<Dim>), kept alive by owner: no copy.
template <std::size_t Columns, class Row>
py::array rows_view(const std::vector<Row>& rows, const py::handle& owner) {
    static_assert(sizeof(Row) == Columns * sizeof(double), "rows must be packed doubles");
    py::array a(py::dtype::of<double>(),
                {static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(Columns)},
                {static_cast<py::ssize_t>(sizeof(Row)), static_cast<py::ssize_t>(sizeof(double))},
                reinterpret_cast<const double*>(rows.data()), owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
}

/// A read-only numpy view of a vector of doubles, kept alive by owner.
py::array vector_view(const std::vector<double>& v, const py::handle& owner);

/// Positions or velocities of a snapshot as a read-only view (N, D), kept alive by owner.
template <int D> py::array vectors_view(const std::vector<Vec<D>>& v, const py::handle& owner) {
    return rows_view<static_cast<std::size_t>(D)>(v, owner);
}

/// Spins of a snapshot: a read-only view (N, 1) in 2D (about the axis normal to the plane)
/// and (N, 3) in 3D; a new array of zeros when the engine does not track rotation, and
/// (N, 0) in 1D (no rotation).
template <int D> py::object spins_view(const Snapshot<D>& s, const py::handle& owner) {
    constexpr auto columns = static_cast<std::size_t>(spin_components<D>);
    // Read-only like every array of a snapshot: zeros (N, 0) in 1D, and zeros for a snapshot
    // without spins (the engines always give them in 2D and 3D).
    auto zeros = [&] {
        py::object z = py::module_::import("numpy").attr("zeros")(py::make_tuple(s.size(), columns));
        z.attr("setflags")(py::arg("write") = false);
        return z;
    };
    if constexpr (columns == 0) {
        return zeros();
    } else {
        if (s.spin.empty()) return zeros();
        return rows_view<columns>(s.spin, owner);
    }
}

} // namespace vibrobed::python
