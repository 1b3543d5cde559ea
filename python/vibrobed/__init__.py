"""vibrobed: vibrated granular beds by soft-sphere MD and event-driven hard spheres.

The same C++ library as the ``vibrobed`` command line, so the same scenario gives the same
numbers, bit for bit::

    import vibrobed
    s = vibrobed.Scenario.load("examples/fig5_n50_f40_alpha10.toml")
    r = vibrobed.run(s.set("run.measure_cycles", 200))
    print(r.summary["delta_h"], r.summary["delta_h_error"])

Scenarios (``Scenario``), one run (``run`` -> ``Result``), an engine stepped by hand
(``Engine``, ``Snapshot`` and the observables ``h_cm``, ``density_profile``,
``kinetic_energy``, ``potential_energy``), sweeps into a results store (``sweep``,
``load_sweep``) and power-law fits (``fit``). Bad input raises ``ScenarioError`` (with
``.key``, ``.value``, ``.rule``), a physics breakdown ``SimulationError``. SI units
throughout (docs/UNITS.md). Ctrl-C stops a run, an engine or a sweep with
KeyboardInterrupt. See docs/python.md.
"""
import os as _os

from . import _vibrobed
from ._progress import ProgressBar
from ._results import Result
from ._vibrobed import (Engine, Scenario, ScenarioError, SimulationError, Snapshot,
                        density_profile, fit, h_cm, kinetic_energy, potential_energy, rotational_energy,
                        resting_height)

__version__ = _vibrobed.__version__

__all__ = ["Engine", "Result", "Scenario", "ScenarioError", "SimulationError", "Snapshot",
           "density_profile", "fit", "h_cm", "kinetic_energy", "load_sweep", "potential_energy",
           "rotational_energy",
           "resting_height", "run", "sweep", "ProgressBar", "__version__"]


def _progress_callback(progress, label):
    """(callback, bar) for progress=True (a bar on stderr), a callable, or False/None."""
    if progress is True:
        bar = ProgressBar(label)
        return bar.update, bar
    if callable(progress):
        return progress, None
    return None, None


def run(scenario, out=None, progress=True):
    """Runs one simulation, as ``vibrobed run``, and returns a ``Result``.

    Args:
        scenario: a ``Scenario``, the path of a scenario file, or a dict.
        out: a directory (new or empty) to write the files of ``vibrobed run --out``
            (summary.json, profile.csv, timeseries.csv, final.csv, snapshots.xyz); None:
            write nothing.
        progress: True draws a progress bar on stderr; a callable is called as
            ``progress(fraction)``; False shows nothing.

    The GIL is released while the engine runs; Ctrl-C (or any exception raised by the
    progress callable) stops the run and is raised here (KeyboardInterrupt), leaving no
    half-written output file. Raises ScenarioError for bad input (before anything is
    written) and SimulationError for a physics breakdown.
    """
    callback, bar = _progress_callback(progress, "")
    try:
        return Result(_vibrobed._run(scenario, out, callback))
    finally:
        if bar is not None:
            bar.close()


def sweep(spec, jobs=0, out=None, progress=True, retry_failed=False):
    """Runs a parameter sweep into a resumable results store, as ``vibrobed sweep``.

    Args:
        spec: the path of a sweep file (docs/sweeps.md), or a dict with the same keys:
            ``{"base": scenario, "engines": [...], "combine": "product"|"zip",
            "set": {key: value}, "vary": {key: [values] | {"log"|"range": [a, b],
            "count": n}}}``, where base is a path, a ``Scenario`` or a scenario dict.
        jobs: worker threads (0: all cores).
        out: the sweep directory (default for a file: ``<stem>.sweep``; required for a
            dict). An existing one is resumed: stored runs are not repeated.
        progress: True: a bar on stderr; a callable: ``progress(done, total, failed)``.
        retry_failed: rerun the runs this build failed before. By default they are not
            rerun (the engines are deterministic: they would fail the same way) and are
            counted in failed_before and listed in failures; failures recorded by another
            build, and failed LAMMPS runs, are always retried.

    Returns a dict: out, planned, already_done, recovered (complete run directories
    committed before running), ran, resumed (of those, continued from a checkpoint), failed,
    failed_before (not rerun: this build failed them before), elsewhere (runs another
    process holds or finished meanwhile: left to it), jobs (workers
    used), failures (run id: message, for runs that broke down; the others are stored) and
    failure_kinds ("simulation" or "input", in the same order). Read the results with
    ``load_sweep(out)`` and fit them with ``fit(out)``. Ctrl-C stops the runs in progress
    (KeyboardInterrupt); finished runs stay in the store.
    """
    if progress is True:
        bar = ProgressBar("runs ")

        def callback(done, total, failed):
            bar.update(done / total if total else 1.0, f"  {done}/{total}" +
                       (f" ({failed} failed)" if failed else ""))
    else:
        bar, callback = None, (progress if callable(progress) else None)
    try:
        return _vibrobed._sweep(spec, jobs, out, callback, retry_failed)
    finally:
        if bar is not None:
            bar.close()


def load_sweep(directory, store=None, as_dataframe=False):
    """The runs stored in a sweep directory, one entry per run, as a dict of columns.

    Columns (numpy arrays, or lists for objects): run_id, engine, version, point_index, the
    store's numbers (delta_h, delta_h_error, h_cm_phase0, h_cm_mean, A0_omega, alpha, X,
    sigma, max_overlap_over_d, wall_seconds; NaN where unknown), one column per varied
    parameter (e.g. "drive.acceleration"; a run that did not vary it, from another sweep in
    the same store, has its resolved scenario's value there, as ``fit`` reads it), params (dicts), started_at, finished_at, summary
    (the summary.json dicts) and profile (dicts of arrays h, rho, h_over_hcm,
    rho_over_rho0, T, T_h, T_z; the temperatures NaN where unknown, e.g. in runs stored
    before they were measured). Rows are ordered by run id.

    With as_dataframe=True, a pandas DataFrame (pandas is needed only then).
    """
    import numpy as np

    raw = _vibrobed._load_sweep(_os.fspath(directory), store)
    columns = {}
    for name, values in raw.items():
        if name in ("params", "summary", "profile"):
            columns[name] = values
            continue
        arr = np.asarray(values)
        if arr.dtype == object and all(v is None or isinstance(v, (int, float)) for v in values):
            arr = np.array([np.nan if v is None else v for v in values], dtype=float)
        columns[name] = arr
    if as_dataframe:
        try:
            import pandas
        except ImportError as e:
            raise ImportError("load_sweep(as_dataframe=True) needs pandas (Debian: "
                              "python3-pandas); without it you get a dict of numpy arrays") from e
        return pandas.DataFrame(columns)
    return columns
