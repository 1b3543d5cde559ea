"""vibrobed.run: the same numbers as `vibrobed run` on the same scenario and build, bit for
bit, with both engines; the Result's arrays; output files; unknown errors as None."""
import csv
import json
import shutil

import numpy as np
import pytest

import vibrobed
from conftest import cli_summary, without_timings


@pytest.mark.parametrize("engine", ["md", "ed"])
def test_run_equals_the_cli_summary_bit_for_bit(bed_file, tmp_path, engine):
    expected = cli_summary(bed_file, tmp_path / "cli", f'engine="{engine}"')
    s = vibrobed.Scenario.load(bed_file).set("engine", engine)
    r = vibrobed.run(s, progress=False)
    # json.load gives every float exactly (shortest round-trip text), so == is bit-identical.
    assert without_timings(r.summary) == without_timings(expected)
    assert r.summary["engine"] == engine
    if engine == "ed":
        assert r.summary["events_per_wall_second"] > 0


def test_result_arrays_and_files_match_the_cli(bed_file, tmp_path):
    expected = cli_summary(bed_file, tmp_path / "cli")
    r = vibrobed.run(bed_file, out=tmp_path / "py", progress=False)
    for name in ("profile.csv", "timeseries.csv", "final.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    written = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert without_timings(written) == without_timings(expected)
    # Structured arrays at full precision; the CSV files hold 9 significant digits.
    assert r.profile.dtype.names == ("h", "rho", "h_over_hcm", "rho_over_rho0", "T", "T_h", "T_z")
    # Temperatures where at least two beads were seen, NaN (unknown) elsewhere; the CSV's
    # empty cells are the same bins.
    prows = [l.split(",") for l in (tmp_path / "cli" / "profile.csv").read_text().splitlines()
             if l and not l.startswith("#")][1:]
    assert len(prows) == len(r.profile)
    for row, rec in zip(prows, r.profile):
        for name, cell in zip(("T", "T_h", "T_z"), row[4:]):
            assert (cell == "") == bool(np.isnan(rec[name]))
            if cell:
                assert rec[name] >= 0.0 and float(cell) == pytest.approx(rec[name], rel=1e-8)
    seen = r.profile["rho"] > 0
    assert np.all(np.isnan(r.profile["T"][~seen]))
    assert np.count_nonzero(~np.isnan(r.profile["T"])) >= 5
    assert len(r.timeseries) == 12
    rows = list(csv.DictReader(line for line in open(tmp_path / "cli" / "timeseries.csv")
                               if not line.startswith("#")))
    np.testing.assert_allclose(r.timeseries["h_cm_phase0"], [float(x["h_cm_phase0"]) for x in rows],
                               rtol=1e-8)
    assert list(r.timeseries["cycle"]) == list(range(12))
    assert np.sum(r.profile["rho"]) * (r.profile["h"][1] - r.profile["h"][0]) == pytest.approx(
        1.0 - expected["diagnostics"]["profile_outside_fraction"])
    # The final state is final.csv's, exactly.
    # (the state CSV format: comment lines, a header naming the columns, one row per bead)
    rows = [l for l in (tmp_path / "cli" / "final.csv").read_text().splitlines()
            if l and not l.startswith("#")]
    assert rows[0].split(",")[:5] == ["x", "z", "vx", "vz", "diameter"]
    final = np.loadtxt(rows[1:], delimiter=",", ndmin=2)
    assert np.array_equal(r.final.positions, final[:, 0:2])
    assert np.array_equal(r.final.velocities, final[:, 2:4])
    assert np.array_equal(r.final.diameters, final[:, 4])
    assert r.out == str(tmp_path / "py")
    assert vibrobed.h_cm(r.final) == pytest.approx(np.mean(final[:, 1]), rel=1e-15)


def test_bad_input_raises_before_anything_is_written(bed_file, tmp_path):
    with pytest.raises(vibrobed.ScenarioError):
        vibrobed.run({"particles": {"count": 3}}, out=tmp_path / "never", progress=False)
    assert not (tmp_path / "never").exists()
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("precious")
    with pytest.raises(vibrobed.ScenarioError) as info:
        vibrobed.run(bed_file, out=tmp_path / "full", progress=False)
    assert "--out" in str(info.value)
    assert (tmp_path / "full" / "x").read_text() == "precious"
    # A LAMMPS run refuses what LAMMPS cannot express before anything is written.
    with pytest.raises(vibrobed.ScenarioError) as info:
        vibrobed.run(vibrobed.Scenario.load(bed_file).set("engine", "lammps")
                     .set("particles.polydispersity", 0.2), out=tmp_path / "lmp", progress=False)
    assert info.value.key == "particles.polydispersity"
    assert not (tmp_path / "lmp").exists()


def test_short_run_has_unknown_errors_and_progress_reaches_one(bed_file):
    seen = []
    s = vibrobed.Scenario.load(bed_file).set("run.measure_cycles", 5)
    r = vibrobed.run(s, progress=seen.append)
    assert r.summary["delta_h_error"] is None and r.delta_h_error is None
    assert r.summary["h_cm_phase0_error"] is None
    assert "n/a" in repr(r)
    assert seen and seen[-1] == 1.0 and seen == sorted(seen)


def test_progress_bar_is_drawn_on_stderr(bed_file, capsys):
    vibrobed.run(bed_file, progress=True)
    assert "100.0%" in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("lmp") is None, reason="LAMMPS (lmp) is not installed")
def test_lammps_run_equals_the_cli(bed_file, tmp_path):
    # engine = "lammps": the deck exported, run by LAMMPS and imported, as `vibrobed run
    # --engine lammps` does; the same LAMMPS run gives the same numbers.
    expected = cli_summary(bed_file, tmp_path / "cli", 'engine="lammps"')
    s = vibrobed.Scenario.load(bed_file).set("engine", "lammps")
    r = vibrobed.run(s, out=tmp_path / "py", progress=False)
    assert r.summary["engine"] == "lammps"
    assert without_timings(r.summary) == without_timings(expected)
    for name in ("profile.csv", "timeseries.csv", "final.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert (tmp_path / "py" / "lammps" / "in.lammps").is_file()
    assert len(r.timeseries) == 12 and np.all(np.isfinite(r.timeseries["h_cm_phase0"]))
    assert r.final.positions.shape == (20, 2)
    # Without out, in a temporary directory that is gone afterwards.
    r2 = vibrobed.run(s, progress=False)
    assert r2.out is None
    assert without_timings(r2.summary) == without_timings(r.summary)
