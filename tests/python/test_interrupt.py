"""Ctrl-C and the GIL: a KeyboardInterrupt stops a run, an engine and a sweep cleanly (no
half-written output, the module still works), and other Python threads run while the
engines do."""
import _thread
import shutil
import threading
import time

import pytest

import vibrobed
from conftest import SMALL_BED

# Long enough that it cannot finish before the interrupt (thousands of cycles).
LONG = {"run.transient_cycles": 100000, "run.measure_cycles": 100000}


def interrupt_soon(delay=0.3):
    t = threading.Timer(delay, _thread.interrupt_main)
    t.start()
    return t


def test_keyboard_interrupt_stops_a_run_cleanly(tmp_path):
    s = vibrobed.Scenario.from_toml(SMALL_BED).set(LONG)
    timer = interrupt_soon()
    with pytest.raises(KeyboardInterrupt):
        vibrobed.run(s, out=tmp_path / "run", progress=False)
    timer.join()
    # Nothing half-written: the directory exists (made before the run) but holds no result.
    assert not (tmp_path / "run" / "summary.json").exists()
    assert not list((tmp_path / "run").glob("*.tmp"))
    # And the module still works.
    r = vibrobed.run(vibrobed.Scenario.from_toml(SMALL_BED), progress=False)
    assert r.summary["samples"] == 12 * 4  # measure_cycles x samples_per_cycle


@pytest.mark.skipif(shutil.which("lmp") is None, reason="LAMMPS (lmp) is not installed")
def test_keyboard_interrupt_stops_a_lammps_run(tmp_path):
    # (LONG would be refused: a LAMMPS deck is one run of at most 2^31 - 1 steps.)
    s = vibrobed.Scenario.from_toml(SMALL_BED).set(
        {"engine": "lammps", "run.transient_cycles": 1000, "run.measure_cycles": 50000})
    timer = interrupt_soon(1.0)
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        vibrobed.run(s, out=tmp_path / "run", progress=False)
    timer.join()
    assert time.monotonic() - started < 30.0  # LAMMPS was stopped, not waited for
    # No imported result; the deck and LAMMPS's files stay in out/lammps, as with the CLI.
    assert not (tmp_path / "run" / "summary.json").exists()
    assert (tmp_path / "run" / "lammps" / "in.lammps").is_file()


@pytest.mark.parametrize("engine", ["md", "ed"])
def test_keyboard_interrupt_stops_an_engine_at_a_consistent_state(engine):
    e = vibrobed.Engine(vibrobed.Scenario.from_toml(SMALL_BED).set("engine", engine))
    timer = interrupt_soon()
    with pytest.raises(KeyboardInterrupt):
        e.advance_to(1e6)
    timer.join()
    t = e.time
    assert 0.0 < t < 1e6
    e.advance_to(t + 0.01)  # it goes on from where it stopped
    assert e.time == pytest.approx(t + 0.01)


def test_keyboard_interrupt_stops_a_sweep_and_keeps_finished_runs(tmp_path):
    base = vibrobed.Scenario.from_toml(SMALL_BED).set(LONG)
    timer = interrupt_soon()
    with pytest.raises(KeyboardInterrupt):
        vibrobed.sweep({"base": base, "vary": {"drive.acceleration": [6.0, 8.0]}},
                       jobs=2, out=tmp_path / "sw", progress=False)
    timer.join()
    assert not list((tmp_path / "sw" / "runs").glob("*/summary.json"))


def test_gil_is_released_while_an_engine_runs():
    """A Python thread counts while run() works; the progress callback (called with the GIL
    held between cycles) sees the count grow between its calls, which it could not if the
    engine held the GIL."""
    stop = threading.Event()
    count = [0]

    def counter():
        while not stop.is_set():
            count[0] += 1

    seen = []
    s = vibrobed.Scenario.from_toml(SMALL_BED).set({"run.transient_cycles": 20,
                                                     "run.measure_cycles": 300})
    worker = threading.Thread(target=counter)
    worker.start()
    try:
        vibrobed.run(s, progress=lambda f: seen.append(count[0]))
    finally:
        stop.set()
        worker.join()
    grew = sum(b > a for a, b in zip(seen, seen[1:]))
    assert len(seen) >= 3
    assert grew >= (len(seen) - 1) // 2, seen
