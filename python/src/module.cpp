// The extension module vibrobed._vibrobed; the package vibrobed (python/vibrobed/) wraps it.
#include "bindings.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/core/version.hpp"

namespace py = pybind11;
using namespace vibrobed;
using namespace vibrobed::python;

PYBIND11_MODULE(_vibrobed, m) {
    m.doc() = "vibrobed's C++ library for Python: scenarios, runs, engines, sweeps and fits "
              "(the package `vibrobed` documents the interface).";
    m.attr("__version__") = std::string(version);

    // Bad input: the CLI's one-line message, with its parts. Subclasses ValueError.
    static py::exception<InputError> scenario_error(m, "ScenarioError", PyExc_ValueError);
    scenario_error.doc() =
        "Bad scenario, sweep or other input: the same one-line message as the command line "
        "(str(e)), with .key (the dotted scenario key, or None when the error has no single "
        "key, e.g. a file that cannot be read), .value (the offending value as written, or "
        "None) and .rule (what is allowed).";
    // A physics breakdown during a run (beads passing through each other, ...).
    static py::exception<SimulationError> simulation_error(m, "SimulationError",
                                                           PyExc_RuntimeError);
    simulation_error.doc() = "A physics breakdown during a run (the command line's exit status 3).";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const InputError& e) {
            py::object err = py::reinterpret_borrow<py::object>(scenario_error)(py::str(e.what()));
            err.attr("key") = e.key() ? py::object(py::str(*e.key())) : py::none();
            err.attr("value") = e.value() ? py::object(py::str(*e.value())) : py::none();
            err.attr("rule") = py::str(e.rule());
            PyErr_SetObject(scenario_error.ptr(), err.ptr());
        } catch (const SimulationError& e) {
            PyErr_SetString(simulation_error.ptr(), e.what());
        }
    });

    bind_scenario(m);
    bind_run(m);
    bind_engine(m);
    bind_sweep(m);
}
