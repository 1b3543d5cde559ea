"""Shared set-up of the Python tests: the built CLI (VIBROBED_CLI), the source tree
(VIBROBED_SOURCE_DIR), a small fast bed, and running the CLI for comparison."""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("VIBROBED_SOURCE_DIR",
                                     pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("VIBROBED_CLI", "vibrobed")

# 20 beads, a few cycles: a run takes a fraction of a second with either engine.
SMALL_BED = """seed = 3
[particles]
count = 20
diameter = 1e-3
[box]
width = 8e-3
[drive]
frequency = 50.0
acceleration = 8.0
[contact]
restitution = 0.9
contact_time = 5e-5
[run]
transient_cycles = 5
measure_cycles = 12
samples_per_cycle = 4
"""


@pytest.fixture
def bed_file(tmp_path):
    p = tmp_path / "bed.toml"
    p.write_text(SMALL_BED)
    return p


def cli(*args, check=True):
    """Runs the vibrobed CLI; returns the CompletedProcess (text)."""
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                       stdin=subprocess.DEVNULL)
    if check and r.returncode != 0:
        raise AssertionError(f"vibrobed {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}")
    return r


def without_timings(summary):
    s = dict(summary)
    s.pop("wall_seconds", None)
    s.pop("events_per_wall_second", None)
    return s


def cli_summary(scenario_path, out_dir, *sets):
    args = ["run", scenario_path, "--quiet", "--out", out_dir]
    for s in sets:
        args += ["--set", s]
    cli(*args)
    return json.loads((pathlib.Path(out_dir) / "summary.json").read_text())
