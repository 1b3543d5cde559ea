#include "bindings.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/io/profile_table.hpp"
#include "vibrobed/io/summary.hpp"
#include "vibrobed/io/writers.hpp"
#include "vibrobed/lammps/lammps_export.hpp"
#include "vibrobed/lammps/lammps_import.hpp"
#include "vibrobed/lammps/lammps_run.hpp"
#include "vibrobed/observe/com_height.hpp"
#include "vibrobed/observe/density_profile.hpp"
#include "vibrobed/observe/rotation.hpp"
#include "vibrobed/observe/sampler.hpp"
#include "vibrobed/runner/run.hpp"
#include "vibrobed/runner/run_output.hpp"

#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fmt/format.h>
#include <unistd.h>

namespace vibrobed::python {
namespace {

namespace fs = std::filesystem;

py::dict timeseries_columns(const Measurement& m) {
    const auto n = static_cast<py::ssize_t>(m.cycles.size());
    py::array_t<std::int64_t> cycle(n), pair(n), wall(n), plate(n);
    py::array_t<double> time(n), h0(n), hmean(n), ek(n), ep(n), overlap(n);
    bool counted = true, overlaps = true;
    for (py::ssize_t k = 0; k < n; ++k) {
        const auto& r = m.cycles[static_cast<std::size_t>(k)];
        cycle.mutable_at(k) = static_cast<std::int64_t>(r.cycle);
        time.mutable_at(k) = r.time;
        h0.mutable_at(k) = r.com_height;
        hmean.mutable_at(k) = r.cycle_mean_height;
        ek.mutable_at(k) = r.kinetic_energy;
        ep.mutable_at(k) = r.potential_energy;
        // Engines that do not count collisions or overlaps leave them unset; their columns
        // are then left out (below), as summary.json has null and timeseries.csv empty cells.
        counted = counted && r.collisions.has_value();
        overlaps = overlaps && r.max_overlap.has_value();
        if (r.collisions) {
            pair.mutable_at(k) = static_cast<std::int64_t>(r.collisions->pair);
            wall.mutable_at(k) = static_cast<std::int64_t>(r.collisions->wall);
            plate.mutable_at(k) = static_cast<std::int64_t>(r.collisions->plate);
        }
        if (r.max_overlap) overlap.mutable_at(k) = *r.max_overlap;
    }
    py::dict d;
    d["cycle"] = cycle;
    d["time"] = time;
    d["h_cm_phase0"] = h0;
    d["h_cm_cycle_mean"] = hmean;
    d["kinetic_energy"] = ek;
    d["potential_energy"] = ep;
    if (counted) {
        d["pair_collisions"] = pair;
        d["wall_collisions"] = wall;
        d["plate_collisions"] = plate;
    }
    if (overlaps) d["max_overlap"] = overlap;
    return d;
}

/// A run on LAMMPS (engine = "lammps"): the deck exported and run by the scenario's
/// [lammps] launcher in out/lammps (or a temporary directory, removed afterwards), its
/// output imported; out gets the imported results as `vibrobed run --engine lammps` writes
/// them. Ctrl-C stops LAMMPS. No progress is reported (LAMMPS runs as one process).
py::dict run_on_lammps(const RunConfig& config, const std::string& dir) {
    check_lammps_export(config);
    check_lammps_programs(config.lammps);
    std::unique_ptr<DirectoryLock> claim;
    fs::path work;
    bool temporary = false;
    if (!dir.empty()) {
        claim = claim_new_directory(dir);
        work = fs::path(dir) / "lammps";
    } else {
        static std::atomic<unsigned> serial{0};
        work = fs::temp_directory_path() /
               fmt::format("vibrobed-lammps-{}-{}", static_cast<long>(::getpid()), serial++);
        temporary = true;
    }
    Interruptible interrupt;
    std::optional<LammpsImport> result;
    // LAMMPS runs in a worker thread; this thread polls for Ctrl-C, which stops it.
    const std::exception_ptr failure = run_polling(interrupt, [&] {
        result = run_lammps(config, work.string(), &interrupt.token());
        if (!dir.empty()) write_lammps_results(*result, dir);
    });
    if (temporary) {
        std::error_code ec;
        fs::remove_all(work, ec);
    }
    interrupt.rethrow_pending();
    if (failure) {
        // As `vibrobed run --engine lammps`: out keeps the deck and LAMMPS's log (out/lammps)
        // of a failed run, for a look at what LAMMPS said.
        try {
            std::rethrow_exception(failure);
        } catch (const Cancelled&) {
            throw std::runtime_error("run cancelled");
        }
    }
    py::dict d;
    d["summary"] = to_python(summary_to_json(lammps_summary(*result)));
    d["profile"] = profile_columns(profile_table(result->result.measurement));
    d["timeseries"] = timeseries_columns(result->result.measurement);
    d["final"] = py::cast(PySnapshot{result->result.final_state});
    d["warnings"] = py::cast(result->result.warnings);
    d["out"] = dir.empty() ? py::object(py::none()) : py::object(py::str(dir));
    return d;
}

py::dict run(const py::object& scenario_arg, const py::object& out, const py::object& progress) {
    const Scenario scenario = scenario_from(scenario_arg);
    const RunConfig& config = scenario.config();
    if (config.engine == EngineKind::lammps)
        return run_on_lammps(config, out.is_none() ? std::string() : to_json(out).get<std::string>());
    preflight(config); // bad input raises before anything is written
    Interruptible interrupt;
    RunCallbacks cb;
    cb.cancel = &interrupt.token();
    double fraction = 0.0;
    const bool report = !progress.is_none();
    cb.progress = [&](double f) {
        fraction = f;
        if (f >= 1.0) interrupt.force_next();
        interrupt.poll([&] {
            if (report) progress(fraction);
        });
    };
    const std::string dir = out.is_none() ? std::string() : to_json(out).get<std::string>();
    std::optional<RunResult> result;
    bool cancelled = false;
    {
        py::gil_scoped_release release;
        try {
            result = dir.empty() ? run_scenario(config, cb) : run_into_directory(config, dir, cb);
        } catch (const Cancelled&) {
            cancelled = true;
        }
    }
    interrupt.rethrow_pending();
    if (cancelled) throw std::runtime_error("run cancelled"); // only poll() cancels, with a cause
    py::dict d;
    d["summary"] = to_python(summary_json(config, *result));
    d["profile"] = profile_columns(profile_table(result->measurement));
    d["timeseries"] = timeseries_columns(result->measurement);
    d["final"] = py::cast(PySnapshot{result->final_state});
    d["warnings"] = py::cast(result->warnings);
    d["out"] = dir.empty() ? py::object(py::none()) : py::object(py::str(dir));
    return d;
}

py::dict density_profile_of(const PySnapshot& snap, std::size_t bins, const py::object& max_height) {
    return snap.visit([&](const auto& s) {
        double top = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i)
            top = std::max(top, s.position[i].z() + 0.5 * s.diameter[i]);
        const bool grow = max_height.is_none();
        const double h = grow ? std::max(top, 1e-300) : max_height.cast<double>();
        if (!(h > 0.0)) throw InputError("max_height", fmt::format("{}", h), "must be > 0 [m]");
        if (bins < 1) throw InputError("bins", "0", "must be >= 1");
        DensityProfile p(bins, grow ? h * (1.0 + 1e-12) : h, false);
        p.add(s);
        Measurement m;
        m.profile = p;
        m.com_height_phase0.mean = com_height(s);
        py::dict d = profile_columns(profile_table(m));
        d["outside_fraction"] = p.outside_fraction();
        return d;
    });
}

int dimension_of(const PySnapshot& s) { return static_cast<int>(s.s.index()) + 1; }

} // namespace

void bind_run(py::module_& m) {
    py::class_<PySnapshot>(m, "Snapshot", R"(The bed at one instant (observe/snapshot.hpp), SI units.

Its arrays are read-only numpy views of the snapshot's own storage (no copy); copy them
(np.array(s.positions)) to change them. Beads are in input order. A position has the
scenario's dimension D: (z) in 1D, (x, z) in 2D, (x, y, z) in 3D, z the height above the
plate's mean position.)")
        .def_property_readonly("time", [](const PySnapshot& s) { return s.visit([](const auto& x) { return x.time; }); },
                               "t [s].")
        .def_property_readonly("dimension", &dimension_of, "D: 1, 2 or 3.")
        .def_property_readonly(
            "positions", [](const py::object& self) {
                return self.cast<const PySnapshot&>().visit(
                    [&](const auto& s) { return vectors_view(s.position, self); });
            },
            "Bead centres [m], shape (N, D): (z), (x, z) or (x, y, z).")
        .def_property_readonly(
            "velocities", [](const py::object& self) {
                return self.cast<const PySnapshot&>().visit(
                    [&](const auto& s) { return vectors_view(s.velocity, self); });
            },
            "Velocities [m/s], shape (N, D).")
        .def_property_readonly(
            "spins",
            [](const py::object& self) {
                return self.cast<const PySnapshot&>().visit(
                    [&](const auto& s) { return spins_view(s, self); });
            },
            "Angular velocities [1/s]: shape (N, 1) in 2D (about the axis normal to the plane, "
            "positive counter-clockwise with x right and z up), (N, 3) in 3D, (N, 0) in 1D; "
            "read-only, as every array of a snapshot (zeros for smooth beads).")
        .def_property_readonly(
            "diameters",
            [](const py::object& self) {
                return self.cast<const PySnapshot&>().visit(
                    [&](const auto& s) { return vector_view(s.diameter, self); });
            },
            "Diameters [m], shape (N,).")
        .def_property_readonly(
            "masses",
            [](const py::object& self) {
                return self.cast<const PySnapshot&>().visit(
                    [&](const auto& s) { return vector_view(s.mass, self); });
            },
            "Masses [kg], shape (N,).")
        .def_property_readonly("plate_position",
                               [](const PySnapshot& s) { return s.visit([](const auto& x) { return x.plate_position; }); },
                               "Plate height z0(t) [m].")
        .def_property_readonly("plate_velocity",
                               [](const PySnapshot& s) { return s.visit([](const auto& x) { return x.plate_velocity; }); },
                               "Plate velocity [m/s].")
        .def_property_readonly("elastic_energy",
                               [](const PySnapshot& s) { return s.visit([](const auto& x) { return x.elastic_energy; }); },
                               "Energy in the springs of open contacts [J] (MD; 0 in ED).")
        .def("__len__", [](const PySnapshot& s) { return s.visit([](const auto& x) { return x.size(); }); })
        .def("__repr__", [](const PySnapshot& s) {
            return s.visit([&](const auto& x) {
                return fmt::format("<vibrobed.Snapshot {}D t = {:.6g} s, N = {}, h_cm = {:.4g} m>",
                                   dimension_of(s), x.time, x.size(), com_height(x));
            });
        });

    m.def("_run", &run, py::arg("scenario"), py::arg("out") = py::none(),
          py::arg("progress") = py::none(),
          "Runs a scenario (see vibrobed.run); progress(fraction) is called with the GIL held.");
    m.def("h_cm", [](const PySnapshot& s) { return s.visit([](const auto& x) { return com_height(x); }); },
          py::arg("snapshot"),
          "h_cm [m]: the mean height of the bead centres (all beads weighted equally).");
    m.def("kinetic_energy", [](const PySnapshot& s) { return s.visit([](const auto& x) { return kinetic_energy(x); }); },
          py::arg("snapshot"), "E_kin = sum m v^2/2 [J].");
    m.def("potential_energy",
          [](const PySnapshot& s, double g) {
              if (!(g >= 0.0 && std::isfinite(g)))
                  throw InputError("g", fmt::format("{}", g), "must be finite and >= 0 [m/s^2]");
              return s.visit([&](const auto& x) { return potential_energy(x, g); });
          },
          py::arg("snapshot"), py::arg("g") = 9.81,
          "E_pot = sum m g z [J], z from the plate's mean position.");
    m.def("rotational_energy",
          [](const PySnapshot& s) { return s.visit([](const auto& x) { return rotation_sample(x).rotational_energy; }); },
          py::arg("snapshot"), "E_rot = sum I w^2/2 [J] (0 when the engine does not track rotation).");
    m.def("density_profile", &density_profile_of, py::arg("snapshot"), py::arg("bins") = 100,
          py::arg("max_height") = py::none(),
          R"(The number-density profile of one snapshot: a dict of numpy arrays h [m] (bin
centres), rho [1/m] (sum rho dh = 1), h_over_hcm, rho_over_rho0 (rho0 = 1/h_cm), the
temperatures T, T_h, T_z [J] of the beads in each bin (NaN where unknown), and
outside_fraction. bins equal bins over [0, max_height); max_height None: up to the top of
the highest bead.)");
    m.def("resting_height",
          [](double n, double n_b, double d0) {
              if (!(n >= 1.0 && std::isfinite(n)))
                  throw InputError("n", fmt::format("{}", n), "must be finite and >= 1 (beads)");
              if (!(n_b > 0.0 && std::isfinite(n_b)))
                  throw InputError("n_b", fmt::format("{}", n_b),
                                   "must be finite and > 0 (beads per layer)");
              if (!(d0 > 0.0 && std::isfinite(d0)))
                  throw InputError("d0", fmt::format("{}", d0), "must be finite and > 0 [m]");
              return resting_com_height(n, n_b, d0);
          },
          py::arg("n"), py::arg("n_b"), py::arg("d0"),
          "h_cm0 [m] of N beads of diameter d0 [m] with n_b beads per layer (Eq. 14).");
}

} // namespace vibrobed::python
