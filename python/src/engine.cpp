#include "bindings.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/md/md_engine.hpp"
#include "vibrobed/core/dimension.hpp"
#include "vibrobed/observe/rotation.hpp"
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/runner/run.hpp"
#include "vibrobed/scenario/initial_state.hpp"
#ifdef VIBROBED_HAVE_ED
#include "vibrobed/ed/ed_engine.hpp"
#endif

#include <cmath>
#include <fmt/format.h>
#include <memory>
#include <variant>

namespace vibrobed::python {
namespace {

/// vibrobed.Engine: one engine (MD or ED, by the scenario; 1D, 2D or 3D, by its dimension)
/// stepped from Python on the engines' public interface (advance_to, time, snapshot, stats).
class PyEngine {
  public:
    explicit PyEngine(const Scenario& scenario) : config_(scenario.config()) {
        if (config_.engine == EngineKind::lammps)
            throw InputError("engine", "\"lammps\"",
                             "vibrobed.Engine steps vibrobed's own engines, \"md\" or \"ed\"; "
                             "vibrobed.run and vibrobed.sweep run scenarios on LAMMPS");
        preflight(config_);
        with_dimension(config_.scenario.dim, [&](auto d) {
            constexpr int D = decltype(d)::value;
            // The state run_scenario starts from (the ED lattice with its play).
            const auto init = run_initial_state<D>(config_);
            if (config_.engine == EngineKind::md) {
                engine_ = std::make_unique<MdEngine<D>>(config_.scenario, resolved_md_options(config_), init);
            } else {
#ifdef VIBROBED_HAVE_ED
                engine_ = std::make_unique<EdEngine<D>>(config_.scenario, config_.ed, init);
#else
                throw InputError("engine", "\"ed\"", "this build has no event-driven engine");
#endif
            }
        });
    }

    [[nodiscard]] double time() const {
        return std::visit([](const auto& e) { return e->time(); }, engine_);
    }
    [[nodiscard]] AnySnapshot snapshot() const {
        return std::visit([](const auto& e) { return AnySnapshot{e->snapshot()}; }, engine_);
    }
    [[nodiscard]] EngineStats stats() const {
        return std::visit([](const auto& e) { return e->stats(); }, engine_);
    }
    [[nodiscard]] const RunConfig& config() const { return config_; }
    [[nodiscard]] int dimension() const { return config_.scenario.dim; }
    /// The engine's own diameters [m], input order (no copy).
    [[nodiscard]] const std::vector<double>& diameters() const {
        return std::visit([](const auto& e) -> const std::vector<double>& { return e->diameters(); },
                          engine_);
    }

    /// Advances to t with the GIL released, one drive period at a time so that Ctrl-C is
    /// seen within a period at the latest (the engines also stop at once on the cancel
    /// token, which poll() sets). The engines are driven only forward, so the trajectory is
    /// the one of a single advance_to(t).
    void advance_to(double t) {
        // MD's time is a whole number of steps: a t within half a step behind it is no step.
        const double slack = std::visit(
            [](const auto& e) {
                if constexpr (requires { e->timestep(); }) return 0.5 * e->timestep();
                else return 0.0;
            },
            engine_);
        if (!(t >= time() - slack) || !std::isfinite(t))
            throw InputError("t", fmt::format("{}", t),
                             fmt::format("must be finite and >= the engine's time {} [s]", time()));
        if (t < time()) return;
        const double chunk = config_.period();
        Interruptible interrupt;
        bool stopped = false;
        {
            py::gil_scoped_release release;
            std::visit(
                [&](auto& e) {
                    for (double next = time() + chunk; next < t && !stopped; next += chunk) {
                        e->advance_to(next);
                        interrupt.poll();
                        stopped = interrupt.token().requested();
                    }
                    if (!stopped) e->advance_to(t);
                },
                engine_);
        }
        interrupt.rethrow_pending();
    }

  private:
    template <int D> using Md = std::unique_ptr<MdEngine<D>>;
#ifdef VIBROBED_HAVE_ED
    template <int D> using Ed = std::unique_ptr<EdEngine<D>>;
    using AnyEngine = std::variant<Md<1>, Md<2>, Md<3>, Ed<1>, Ed<2>, Ed<3>>;
#else
    using AnyEngine = std::variant<Md<1>, Md<2>, Md<3>>;
#endif
    RunConfig config_;
    AnyEngine engine_;
};

py::dict stats_dict(const EngineStats& st) {
    py::dict counters;
    for (const auto& [k, v] : st.extra) counters[py::str(k)] = v;
    py::dict c;
    c["pair"] = st.collisions.pair;
    c["wall"] = st.collisions.wall;
    c["plate"] = st.collisions.plate;
    c["total"] = st.collisions.total();
    py::dict d;
    d["collisions"] = c;
    d["max_overlap"] = st.max_overlap;
    d["counters"] = counters;
    d["warnings"] = py::cast(st.warnings);
    return d;
}

} // namespace

void bind_engine(py::module_& m) {
    py::class_<PyEngine>(m, "Engine", R"(One simulation engine, MD or ED as the scenario's `engine` says, stepped by hand.

    e = vibrobed.Engine(scenario)      # the initial state of the scenario at t = 0
    e.advance_to(0.5)                  # to t = 0.5 s (MD: the nearest whole time step)
    vibrobed.h_cm(e.snapshot())

The MD engine steps with the time step of `vibrobed run` (Scenario.check()["timestep"]),
so stepping to the sample times of a run reproduces the run's samples exactly. The GIL is
released while the engine runs and Ctrl-C raises KeyboardInterrupt between drive periods,
leaving the engine at a consistent state (a whole number of steps or events).

positions, velocities and spins are new arrays (copies) of the state at `time`: MD keeps
predicted Gear states and ED per-bead local times, so the state at `time` is computed, not
stored. diameters is a read-only view (no copy).)")
        .def(py::init([](const py::object& s) { return std::make_unique<PyEngine>(scenario_from(s)); }),
             py::arg("scenario"),
             "Builds the initial state (lattice, random or CSV, as the scenario says) and the engine.")
        .def("advance_to", &PyEngine::advance_to, py::arg("t"),
             "Advances the engine to time t [s] (t >= time).")
        .def_property_readonly("time", &PyEngine::time, "The engine's time t [s].")
        .def_property_readonly("engine", [](const PyEngine& e) { return engine_name(e.config().engine); },
                               R"("md" or "ed".)")
        .def_property_readonly("period", [](const PyEngine& e) { return e.config().period(); },
                               "The drive period T = 1/f [s] (or run.cycle_period).")
        .def(
            "sample_time",
            [](const PyEngine& e, std::size_t cycle, std::size_t j) {
                const auto plan = sampling_plan(e.config());
                if (j >= plan.samples_per_cycle)
                    throw InputError("j", std::to_string(j),
                                     fmt::format("must be < run.samples_per_cycle = {}",
                                                 plan.samples_per_cycle));
                return sample_time(plan, cycle, j);
            },
            py::arg("cycle"), py::arg("j") = 0,
            R"(The time [s] at which `vibrobed run` takes sample j of measured cycle `cycle`:
t0 + (cycle + j/S) T with t0 = run.transient_cycles T, computed exactly as the run does (one
fused multiply-add). Stepping to these times (after the transient cycle ends c T) gives the
run's samples bit for bit; ED positions depend on the time to the last bit, so a time
computed another way may differ by rounding.)")
        .def("snapshot", [](const PyEngine& e) { return PySnapshot{e.snapshot()}; },
             "The state at `time` as a Snapshot (its arrays are views of the snapshot).")
        .def_property_readonly(
            "positions",
            [](const PyEngine& e) {
                py::object s = py::cast(PySnapshot{e.snapshot()});
                return py::object(s.attr("positions"));
            },
            "Bead centres [m] at `time`, shape (N, D): (z), (x, z) or (x, y, z); a new array.")
        .def_property_readonly(
            "velocities",
            [](const PyEngine& e) {
                py::object s = py::cast(PySnapshot{e.snapshot()});
                return py::object(s.attr("velocities"));
            },
            "Velocities [m/s] at `time`, shape (N, D); a new array.")
        .def_property_readonly(
            "spins",
            [](const PyEngine& e) { return py::object(py::cast(PySnapshot{e.snapshot()}).attr("spins")); },
            "Angular velocities [1/s]: shape (N, 1) in 2D, (N, 3) in 3D, (N, 0) in 1D; a new "
            "array (zeros without rotation).")
        .def_property_readonly("dimension", &PyEngine::dimension, "D: 1, 2 or 3 (the scenario's).")
        .def_property_readonly(
            "diameters",
            [](const py::object& self) { return vector_view(self.cast<const PyEngine&>().diameters(), self); },
            "Diameters [m], shape (N,), input order: a read-only view, no copy.")
        .def(
            "energies",
            [](const PyEngine& e) {
                return std::visit(
                    [&](const auto& s) {
                        const double g = e.config().scenario.gravity;
                        const double ek = kinetic_energy(s), ep = potential_energy(s, g);
                        const double er = rotation_sample(s).rotational_energy;
                        py::dict d;
                        d["kinetic"] = ek;
                        d["rotational"] = er;
                        d["potential"] = ep;
                        d["elastic"] = s.elastic_energy;
                        d["total"] = ek + er + ep + s.elastic_energy;
                        return d;
                    },
                    e.snapshot());
            },
            "Energies at `time` [J]: kinetic sum m v^2/2, rotational sum I w^2/2, potential sum "
            "m g z, elastic (MD springs: normal and tangential), total.")
        .def("stats", [](const PyEngine& e) { return stats_dict(e.stats()); },
             "The engine's running diagnostics: collisions {pair, wall, plate, total}, "
             "max_overlap [m], counters (the engine's, as summary.json's diagnostics), warnings.")
        .def("__len__", [](const PyEngine& e) { return e.diameters().size(); })
        .def("__repr__", [](const PyEngine& e) {
            return fmt::format("<vibrobed.Engine {} {}D t = {:.6g} s, N = {}>", engine_name(e.config().engine), e.dimension(),
                               e.time(), e.diameters().size());
        });
}

} // namespace vibrobed::python
