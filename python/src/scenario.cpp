#include "bindings.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"
#include "vibrobed/io/summary.hpp"
#include "vibrobed/runner/run.hpp"

#include <filesystem>
#include <fmt/format.h>

namespace vibrobed::python {

Scenario::Scenario(ScenarioDocument doc) : doc_(std::move(doc)), config_(doc_.config()) {}

void Scenario::set_all(const std::vector<std::pair<std::string, nlohmann::json>>& items) {
    ScenarioDocument next = doc_;
    for (const auto& [k, v] : items) next.set(k, v);
    RunConfig c = next.config(); // throws InputError, leaving this scenario unchanged
    doc_ = std::move(next);
    config_ = std::move(c);
}

bool Scenario::unset(const std::string& key) {
    ScenarioDocument next = doc_;
    const bool had = next.unset(key);
    RunConfig c = next.config();
    doc_ = std::move(next);
    config_ = std::move(c);
    return had;
}

Scenario scenario_from(const py::handle& v) {
    if (py::isinstance<Scenario>(v)) return v.cast<Scenario>();
    if (py::isinstance<py::dict>(v)) return Scenario(ScenarioDocument::from_json(to_json(v)));
    if (py::isinstance<py::str>(v) || py::hasattr(v, "__fspath__"))
        return Scenario(ScenarioDocument::from_file(to_json(v).get<std::string>()));
    throw py::type_error("scenario: give a vibrobed.Scenario, the path of a scenario file or a dict");
}

void bind_scenario(py::module_& m) {
    py::class_<Scenario>(m, "Scenario", R"(A vibrated-bed scenario: the keys and values of a scenario file (docs/scenario.md).

It is always valid: it is interpreted by the same parser as `vibrobed run` when made and
after every change, and a bad key or value raises ScenarioError (with .key, .value and
.rule) and leaves it unchanged. Relative paths (particles.initial) resolve against
`base_dir`, the directory of the file it was loaded from.)")
        .def_static(
            "load", [](const py::object& path) { return scenario_from(path); }, py::arg("path"),
            R"(Reads a scenario file (TOML). Raises ScenarioError, with .key None, if it cannot be read.)")
        .def_static(
            "from_toml",
            [](const std::string& text, const std::string& base_dir) {
                return Scenario(ScenarioDocument::from_toml(text, base_dir));
            },
            py::arg("text"), py::arg("base_dir") = ".",
            "A scenario from TOML text (the format of scenario files).")
        .def_static(
            "from_dict",
            [](const py::dict& d, const std::string& base_dir) {
                return Scenario(ScenarioDocument::from_json(to_json(d), base_dir));
            },
            py::arg("d"), py::arg("base_dir") = ".",
            R"(A scenario from a dict of tables and values, nested as in the TOML file
({"particles": {"count": 50, ...}, ...}); keys may also be dotted ("drive.frequency").
The "scenario" dict of a run's summary is one.)")
        .def(
            "set",
            [](Scenario& s, const py::object& key, const py::object& value) -> Scenario& {
                std::vector<std::pair<std::string, nlohmann::json>> items;
                // A value that is no scenario value is blamed on its key.
                const auto value_of = [](const std::string& k, const py::handle& v) {
                    try {
                        return to_json(v);
                    } catch (const InputError&) {
                        throw InputError(k, py::repr(v).cast<std::string>(),
                                         "must be within -2^63 .. 2^63 - 1 (a scenario integer)");
                    }
                };
                if (py::isinstance<py::dict>(key) && value.is_none()) {
                    for (const auto& [k, v] : key.cast<py::dict>())
                        items.emplace_back(k.cast<std::string>(), value_of(k.cast<std::string>(), v));
                } else
                    items.emplace_back(key.cast<std::string>(), value_of(key.cast<std::string>(), value));
                s.set_all(items);
                return s;
            },
            py::arg("key"), py::arg("value") = py::none(), py::return_value_policy::reference_internal,
            R"(Sets a dotted key, as `vibrobed run --set`: s.set("drive.acceleration", 20).

Several at once, all or nothing: s.set({"drive.amplitude": None, "drive.acceleration": 20})
(None removes a key; the drive takes any two of amplitude, frequency and acceleration).
Returns the scenario itself. Raises ScenarioError for an invalid result, leaving the
scenario unchanged.)")
        .def("unset", &Scenario::unset, py::arg("key"),
             "Removes a dotted key (a default applies again); returns whether it was set.")
        .def(
            "get", [](const Scenario& s, const std::string& key) { return to_python(s.document().get(key)); },
            py::arg("key"), "The value written for a dotted key (None if not set: the default applies).")
        .def(
            "check",
            [](const Scenario& s) {
                preflight(s.config());
                return to_python(nlohmann::json(derived_parameters(s.config())));
            },
            R"(Validates everything that can fail before a run (as `vibrobed check`: also builds
the initial state, e.g. beads that do not fit) and returns the derived parameters as a
dict (summary.json's "derived": t_c, K/m_red, gamma, time step, h_cm0, X, ...; SI units,
docs/FORMATS.md).)")
        .def(
            "derived_table",
            [](const Scenario& s) {
                py::list rows;
                for (const auto& r : derived_rows(derived_parameters(s.config())))
                    rows.append(py::dict(py::arg("name") = r.name, py::arg("symbol") = r.symbol,
                                         py::arg("unit") = r.unit, py::arg("meaning") = r.meaning,
                                         py::arg("value") = r.value ? py::object(py::float_(*r.value))
                                                                    : py::none()));
                return rows;
            },
            "The derived parameters as rows (name, symbol, unit, meaning, value), as `vibrobed check` prints them.")
        .def("to_toml", [](const Scenario& s) { return s.document().to_toml(); },
             "The scenario as TOML (comments are not kept); Scenario.from_toml reads it back.")
        .def("to_dict", [](const Scenario& s) { return to_python(s.document().to_json()); },
             "The keys and values as written (nested dicts).")
        .def("resolved", [](const Scenario& s) { return to_python(resolved_json(s.config())); },
             R"(The resolved scenario: every default filled in (summary.json's "scenario").)")
        .def_property_readonly("engine", [](const Scenario& s) { return engine_name(s.config().engine); },
                               R"("md" or "ed".)")
        .def_property_readonly("base_dir", [](const Scenario& s) { return s.document().base_dir(); },
                               "The directory against which relative paths resolve.")
        .def("copy", [](const Scenario& s) { return Scenario(s); }, "An independent copy.")
        .def("__copy__", [](const Scenario& s) { return Scenario(s); })
        .def("__deepcopy__", [](const Scenario& s, const py::dict&) { return Scenario(s); })
        .def("__eq__",
             [](const Scenario& a, const py::object& b) -> py::object {
                 // Anything but a Scenario is not equal (Python then tries the other side).
                 if (!py::isinstance<Scenario>(b)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
                 return py::bool_(resolved_json(a.config()) == resolved_json(b.cast<const Scenario&>().config()));
             })
        .def("__repr__", [](const Scenario& s) {
            const auto& c = s.config();
            return fmt::format("<vibrobed.Scenario {} engine, N = {}, alpha = {:.4g}, f = {:.4g} Hz>",
                               engine_name(c.engine), c.scenario.particles.count,
                               c.scenario.drive.dimensionless_accel(c.scenario.gravity),
                               c.scenario.drive.frequency);
        });
}

} // namespace vibrobed::python
