"""vibrobed.Engine: stepping by hand reproduces a run's samples exactly; arrays are copies
or views as documented; energies and profiles of snapshots."""
import numpy as np
import pytest

import vibrobed


@pytest.mark.parametrize("engine", ["md", "ed"])
def test_stepping_to_the_sample_times_reproduces_the_run(bed_file, engine):
    s = vibrobed.Scenario.load(bed_file).set("engine", engine)
    r = vibrobed.run(s, progress=False)
    e = vibrobed.Engine(s)
    assert e.engine == engine and e.time == 0.0
    for k in range(12):
        e.advance_to(e.sample_time(k))  # phase zero of measured cycle k
        assert vibrobed.h_cm(e.snapshot()) == r.timeseries["h_cm_phase0"][k], k
        assert r.timeseries["time"][k] == e.sample_time(k)
    e.advance_to(e.sample_time(12))
    final = e.snapshot()
    assert np.array_equal(final.positions, r.final.positions)
    assert np.array_equal(final.velocities, r.final.velocities)
    assert e.stats()["collisions"]["total"] == sum(
        r.summary["diagnostics"]["collisions_total_run"].values())


def test_views_and_copies(bed_file):
    e = vibrobed.Engine(bed_file)
    d = e.diameters
    # diameters: a read-only view of storage the Engine owns, the same memory every time.
    assert not d.flags.owndata and not d.flags.writeable
    assert d.base is e
    assert d.__array_interface__["data"][0] == e.diameters.__array_interface__["data"][0]
    with pytest.raises(ValueError):
        d[0] = 1.0
    # positions, velocities, spins: new arrays of the state at `time` (copies).
    p1, p2 = e.positions, e.positions
    assert p1.shape == (20, 2) and not np.shares_memory(p1, p2)
    assert e.spins.shape == (20, 1) and not e.spins.any()
    e.advance_to(0.05)
    assert not np.array_equal(e.positions, p1)
    # A snapshot's arrays are views of that snapshot.
    snap = e.snapshot()
    assert snap.positions.base is snap and not snap.positions.flags.owndata
    assert len(snap) == 20 and snap.time == e.time


def test_energies_and_observables_of_a_snapshot(bed_file):
    e = vibrobed.Engine(bed_file)
    e.advance_to(0.1)
    s = e.snapshot()
    en = e.energies()
    m = s.masses
    assert en["kinetic"] == pytest.approx(0.5 * np.sum(m * np.sum(s.velocities ** 2, axis=1)),
                                          rel=1e-12)
    assert en["potential"] == pytest.approx(np.sum(m * 9.81 * s.positions[:, 1]), rel=1e-12)
    assert en["kinetic"] == vibrobed.kinetic_energy(s)
    assert vibrobed.h_cm(s) == pytest.approx(np.mean(s.positions[:, 1]), rel=1e-14)
    p = vibrobed.density_profile(s, bins=10)
    dh = p["h"][1] - p["h"][0]
    assert np.sum(p["rho"]) * dh == pytest.approx(1.0)  # sum rho dh = 1
    assert p["outside_fraction"] == 0.0
    # The temperatures of one snapshot, by hand: in each bin with two or more beads,
    # sum m (v - u)^2 / (n - 1) per axis with u the bin's mass-weighted mean velocity.
    top = np.max(s.positions[:, 1] + 0.5 * s.diameters) * (1.0 + 1e-12)
    k = np.minimum((s.positions[:, 1] / (top / 10)).astype(int), 9)
    checked = 0
    for b in range(10):
        sel = k == b
        if np.count_nonzero(sel) < 2:
            assert np.isnan(p["T_z"][b]) and np.isnan(p["T_h"][b])
            continue
        mm, v = m[sel], s.velocities[sel]
        u = np.sum(mm[:, None] * v, axis=0) / np.sum(mm)
        t = np.sum(mm[:, None] * (v - u) ** 2, axis=0) / (np.count_nonzero(sel) - 1)
        assert p["T_h"][b] == pytest.approx(t[0], rel=1e-9, abs=1e-300)
        assert p["T_z"][b] == pytest.approx(t[1], rel=1e-9, abs=1e-300)
        assert p["T"][b] == pytest.approx(0.5 * (t[0] + t[1]), rel=1e-9, abs=1e-300)
        checked += 1
    assert checked >= 2
    # Eq. 14 for the lattice start (N = 20, n_b = 7.5).
    at_rest = vibrobed.Engine(bed_file).snapshot()
    assert vibrobed.h_cm(at_rest) == pytest.approx(vibrobed.resting_height(20, 7.5, 1e-3),
                                                   rel=0.02)


def test_advance_backwards_is_an_error(bed_file):
    e = vibrobed.Engine(bed_file)
    e.advance_to(0.02)
    with pytest.raises(vibrobed.ScenarioError) as info:
        e.advance_to(0.01)
    assert info.value.key == "t"
    # Infinity would never return.
    with pytest.raises(vibrobed.ScenarioError) as info:
        e.advance_to(float("inf"))
    assert info.value.key == "t"


def test_bad_arguments_are_scenario_errors(bed_file):
    # An Engine steps vibrobed's engines: a LAMMPS scenario is not silently run by ED.
    with pytest.raises(vibrobed.ScenarioError) as info:
        vibrobed.Engine(vibrobed.Scenario.load(bed_file).set("engine", "lammps"))
    assert info.value.key == "engine"
    s = vibrobed.Engine(bed_file).snapshot()
    for g in (float("nan"), -1.0):
        with pytest.raises(vibrobed.ScenarioError) as info:
            vibrobed.potential_energy(s, g=g)
        assert info.value.key == "g"
    for args, key in (((10, 0, 1e-3), "n_b"), ((-10, 5, 1e-3), "n"),
                      ((10, 4.5, float("nan")), "d0")):
        with pytest.raises(vibrobed.ScenarioError) as info:
            vibrobed.resting_height(*args)
        assert info.value.key == key


BED_3D = """seed = 5
dimension = 3
[particles]
count = 30
diameter = 1e-3
[box]
width = 4e-3
depth = 4e-3
[drive]
frequency = 50.0
acceleration = 8.0
[contact]
restitution = 0.9
contact_time = 5e-5
friction = 0.3
[ed]
tangential_restitution = 0.5
[run]
transient_cycles = 3
measure_cycles = 6
samples_per_cycle = 2
"""

COLUMN_1D = """seed = 2
dimension = 1
[particles]
count = 5
diameter = 1e-3
[drive]
frequency = 50.0
acceleration = 8.0
[contact]
restitution = 0.9
contact_time = 5e-5
[run]
transient_cycles = 3
measure_cycles = 6
samples_per_cycle = 2
"""


@pytest.mark.parametrize("engine", ["md", "ed"])
def test_a_rough_3d_bed_steps_as_it_runs(tmp_path, engine):
    p = tmp_path / "bed3d.toml"
    p.write_text(BED_3D)
    s = vibrobed.Scenario.load(p).set("engine", engine)
    r = vibrobed.run(s, progress=False)
    e = vibrobed.Engine(s)
    assert e.dimension == 3 and e.positions.shape == (30, 3)
    for k in range(6):
        e.advance_to(e.sample_time(k))
        assert vibrobed.h_cm(e.snapshot()) == r.timeseries["h_cm_phase0"][k], k
    e.advance_to(e.sample_time(6))
    final = e.snapshot()
    assert final.dimension == 3 and r.final.dimension == 3
    assert np.array_equal(final.positions, r.final.positions)
    assert np.array_equal(final.spins, r.final.spins)
    # Friction has spun the beads up: spins are 3-vectors, not all zero.
    assert final.spins.shape == (30, 3) and np.any(final.spins != 0.0)
    en = e.energies()
    inertia = 0.4 * final.masses * (0.5 * final.diameters) ** 2
    assert en["rotational"] == pytest.approx(
        0.5 * np.sum(inertia * np.sum(final.spins ** 2, axis=1)), rel=1e-12)
    assert en["rotational"] == vibrobed.rotational_energy(final) > 0.0


@pytest.mark.parametrize("engine", ["md", "ed"])
def test_the_1d_column_steps_as_it_runs(tmp_path, engine):
    p = tmp_path / "column.toml"
    p.write_text(COLUMN_1D)
    s = vibrobed.Scenario.load(p).set("engine", engine)
    r = vibrobed.run(s, progress=False)
    e = vibrobed.Engine(s)
    assert e.dimension == 1 and e.positions.shape == (5, 1) and e.spins.shape == (5, 0)
    e.advance_to(e.sample_time(6))
    assert np.array_equal(e.snapshot().positions, r.final.positions)
    assert vibrobed.h_cm(e.snapshot()) == pytest.approx(np.mean(e.positions[:, 0]), rel=1e-14)
