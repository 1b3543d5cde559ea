"""vibrobed.sweep, load_sweep and fit: the same store, columns and fits as the CLI."""
import json

import numpy as np
import pytest

import vibrobed
from conftest import SMALL_BED, cli


def small_sweep(tmp_path, **extra):
    base = vibrobed.Scenario.from_toml(SMALL_BED)
    spec = {"base": base, "combine": "zip",
            "vary": {"drive.acceleration": [6.0, 8.0, 10.0, 12.0],
                     "run.measure_cycles": [10, 10, 10, 5]}}
    spec.update(extra)
    return spec


def test_sweep_load_and_fit_agree_with_the_cli(tmp_path):
    report = vibrobed.sweep(small_sweep(tmp_path), jobs=2, out=tmp_path / "sw", progress=False)
    assert report["planned"] == 4 and report["ran"] == 4 and report["failed"] == 0
    assert report["resumed"] == 0 and report["elsewhere"] == 0 and report["recovered"] == 0
    assert report["jobs"] >= 1 and report["failure_kinds"] == []
    runs = vibrobed.load_sweep(tmp_path / "sw")
    assert len(runs["run_id"]) == 4
    assert isinstance(runs["delta_h"], np.ndarray) and runs["delta_h"].dtype == float
    for k in range(4):
        summary = runs["summary"][k]
        assert runs["delta_h"][k] == summary["delta_h"]
        assert runs["drive.acceleration"][k] == runs["params"][k]["drive.acceleration"]
        assert set(runs["profile"][k]) == {"h", "rho", "h_over_hcm", "rho_over_rho0", "T", "T_h",
                                           "T_z"}
    # The 5-cycle run has no error: NaN in the column, None in its summary.
    short = int(np.argmax(np.array(runs["run.measure_cycles"]) == 5))
    assert np.isnan(runs["delta_h_error"][short])
    assert runs["summary"][short]["delta_h_error"] is None
    # fit = `vibrobed fit --json`, and it leaves the run without an error out.
    f = vibrobed.fit(tmp_path / "sw")
    assert f == json.loads(cli("fit", tmp_path / "sw", "--json").stdout)
    assert f["quality"]["n"] == 3 and f["skipped_rows_without_error"] == 1
    c = vibrobed.fit(tmp_path / "sw", y_error="none", where="alpha > 7")
    assert c["quality"]["n"] == 3 and c["quality"]["weighted"] is False
    # A swept scenario key is a quantity as well: against drive.acceleration as against the
    # alpha derived from it (equal but for rounding), in the fit and in the CLI's plot.
    k = vibrobed.fit(tmp_path / "sw", x="drive.acceleration")
    a = vibrobed.fit(tmp_path / "sw", x="alpha")
    assert k["quality"]["n"] == 3
    assert k["a"]["value"] == pytest.approx(a["a"]["value"], rel=1e-9)
    plotted = cli("plot", tmp_path / "sw", "--x", "drive.acceleration", "--linear")
    assert plotted.stdout.startswith("4 points:")
    # Rerunning resumes: nothing is run again.
    again = vibrobed.sweep(small_sweep(tmp_path), out=tmp_path / "sw", progress=False)
    assert again["already_done"] == 4 and again["ran"] == 0


def test_sweep_file_path_and_errors(tmp_path):
    (tmp_path / "bed.toml").write_text(SMALL_BED)
    (tmp_path / "s.toml").write_text('base = "bed.toml"\n[vary]\n"drive.acceleration" = [6.0, 8.0]\n')
    report = vibrobed.sweep(tmp_path / "s.toml", out=tmp_path / "out", progress=False)
    assert report["ran"] == 2
    cli_ids = {line.split()[0] for line in
               cli("sweep", tmp_path / "s.toml", "--dry-run").stdout.splitlines()[:-1]}
    assert set(vibrobed.load_sweep(tmp_path / "out")["run_id"]) == cli_ids
    # A second sweep into the same store varies the seed: the first sweep's runs have the
    # seed of their resolved scenario in that column, as `fit --x seed` reads it.
    (tmp_path / "s2.toml").write_text('base = "bed.toml"\n[vary]\nseed = [7]\n')
    vibrobed.sweep(tmp_path / "s2.toml", out=tmp_path / "out", progress=False)
    runs = vibrobed.load_sweep(tmp_path / "out")
    assert sorted(runs["seed"]) == [3, 3, 7]  # SMALL_BED's seed is 3
    with pytest.raises(vibrobed.ScenarioError) as info:
        vibrobed.sweep({"base": vibrobed.Scenario.from_toml(SMALL_BED),
                        "vary": {"drive.acclerat": [1.0]}}, out=tmp_path / "bad", progress=False)
    assert "drive.acclerat" in str(info.value)
    # A dict has no lines: the message does not point into the TOML it was rendered to.
    assert "<sweep dict>" in str(info.value) and " line " not in str(info.value)
    assert info.value.key == "drive.acclerat"
    assert not (tmp_path / "bad").exists(), "every point is validated before anything is written"
    with pytest.raises(vibrobed.ScenarioError):
        vibrobed.sweep({"base": vibrobed.Scenario.from_toml(SMALL_BED)}, progress=False)  # no out
    with pytest.raises(vibrobed.ScenarioError):
        vibrobed.load_sweep(tmp_path / "nothing")


def test_a_dict_combines_its_axes_in_its_own_order(tmp_path):
    # As a file in file order: the last axis (restitution) varies fastest, so both routes
    # give every run the same point index.
    (tmp_path / "bed.toml").write_text(SMALL_BED)
    (tmp_path / "s.toml").write_text('base = "bed.toml"\n[set]\n"run.measure_cycles" = 4\n'
                                     '[vary]\n"drive.acceleration" = [6.0, 8.0]\n'
                                     '"contact.restitution" = [0.9, 0.95]\n')
    vibrobed.sweep({"base": tmp_path / "bed.toml", "set": {"run.measure_cycles": 4},
                    "vary": {"drive.acceleration": [6.0, 8.0],
                             "contact.restitution": np.array([0.9, 0.95])}},  # numpy too
                   out=tmp_path / "d", progress=False)
    runs = vibrobed.load_sweep(tmp_path / "d")
    by_index = {int(i): (a, e) for i, a, e in zip(runs["point_index"], runs["drive.acceleration"],
                                                  runs["contact.restitution"])}
    assert by_index == {0: (6.0, 0.9), 1: (6.0, 0.95), 2: (8.0, 0.9), 3: (8.0, 0.95)}
    cli_ids = [line.split()[0] for line in
               cli("sweep", tmp_path / "s.toml", "--dry-run").stdout.splitlines()[:-1]]
    order = np.argsort(runs["point_index"])
    assert [runs["run_id"][k] for k in order] == cli_ids


def test_dataframe_only_with_pandas(tmp_path):
    vibrobed.sweep(small_sweep(tmp_path), out=tmp_path / "sw", progress=False)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            vibrobed.load_sweep(tmp_path / "sw", as_dataframe=True)
    else:
        assert len(vibrobed.load_sweep(tmp_path / "sw", as_dataframe=True)) == 4


def test_a_failed_run_is_not_rerun_unless_asked(tmp_path):
    # ED with an event-rate ceiling of 1 per bead per cycle stops with a SimulationError.
    spec = {"base": vibrobed.Scenario.from_toml(SMALL_BED), "engines": ["ed"],
            "vary": {"ed.max_events_per_bead_per_cycle": [1.0]}}
    first = vibrobed.sweep(spec, out=tmp_path / "sw", progress=False)
    assert first["failed"] == 1 and first["failed_before"] == 0
    assert first["failure_kinds"] == ["simulation"]
    again = vibrobed.sweep(spec, out=tmp_path / "sw", progress=False)
    assert again["ran"] == 0 and again["failed"] == 0 and again["failed_before"] == 1
    assert again["failure_kinds"] == ["simulation"]
    assert "failed before with this build" in again["failures"][0]
    retried = vibrobed.sweep(spec, out=tmp_path / "sw", progress=False, retry_failed=True)
    assert retried["failed"] == 1 and retried["failed_before"] == 0
