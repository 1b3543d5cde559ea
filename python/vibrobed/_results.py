"""Result of vibrobed.run: the summary, the profile and time series as numpy arrays, the
final state."""
import numpy as np

PROFILE_FIELDS = ("h", "rho", "h_over_hcm", "rho_over_rho0", "T", "T_h", "T_z")
TIMESERIES_FIELDS = ("cycle", "time", "h_cm_phase0", "h_cm_cycle_mean", "kinetic_energy",
                     "potential_energy", "pair_collisions", "wall_collisions", "plate_collisions",
                     "max_overlap")


def structured(columns, names):
    """A numpy structured array from a dict of equal-length 1-D arrays, fields in `names`
    order; a field the dict lacks (a column the engine does not give, e.g. LAMMPS's
    collision counts) is a float column of NaN (unknown)."""
    n = len(columns[names[0]]) if names else 0
    dtype = [(name, np.asarray(columns[name]).dtype if name in columns else np.float64)
             for name in names]
    out = np.empty(n, dtype=dtype)
    for name in names:
        out[name] = columns[name] if name in columns else np.nan
    return out


class Result:
    """The result of one run (vibrobed.run).

    Attributes:
        summary: dict, the same as the run's summary.json (docs/FORMATS.md): h_cm_phase0,
            delta_h, delta_h_error (None when unknown: fewer than 8 measured cycles),
            sigma, ..., "derived", "diagnostics", "scenario", "warnings", "wall_seconds".
        profile: numpy structured array, fields h [m], rho [1/m], h_over_hcm, rho_over_rho0,
            and the granular temperatures T, T_h (horizontal), T_z (vertical) [J], NaN where
            unknown (a bin no bead visited; T_h in 1D) (profile.csv at full precision).
        timeseries: numpy structured array, one row per measured cycle at phase zero: cycle,
            time [s], h_cm_phase0 [m], h_cm_cycle_mean [m], kinetic_energy [J],
            potential_energy [J], pair_collisions, wall_collisions, plate_collisions,
            max_overlap [m] (timeseries.csv at full precision; NaN in the columns a run
            does not give: a LAMMPS run's collision counts and overlaps).
        final: vibrobed.Snapshot, the state at the end of the run (final.csv).
        warnings: list of str, the physics warnings.
        out: the output directory, or None.
    """

    def __init__(self, raw):
        self.summary = raw["summary"]
        self.profile = structured(raw["profile"], PROFILE_FIELDS)
        self.timeseries = structured(raw["timeseries"], TIMESERIES_FIELDS)
        self.final = raw["final"]
        self.warnings = list(raw["warnings"])
        self.out = raw["out"]

    @property
    def delta_h(self):
        """h_cm - h_cm0 [m] at phase zero."""
        return self.summary["delta_h"]

    @property
    def delta_h_error(self):
        """Its block-averaged standard error [m], or None when unknown."""
        return self.summary["delta_h_error"]

    def __repr__(self):
        s = self.summary
        err = "n/a" if s["delta_h_error"] is None else f"{s['delta_h_error']:.1e}"
        return (f"<vibrobed.Result {s['engine']}: delta_h = {s['delta_h']:.4e} +- {err} m, "
                f"alpha = {s['alpha']:.4g}, X = {s['X']:.4g}>")
