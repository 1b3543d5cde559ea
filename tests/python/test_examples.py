"""examples/python: the scripts run and write their figure and animation, and the notebook
executes headless (nbclient) with its outputs stripped in the repository. Short settings
keep each to a few seconds."""
import json
import os
import subprocess
import sys

import nbformat
import pytest
from nbclient import NotebookClient

from conftest import SOURCE

EXAMPLES = SOURCE / "examples" / "python"


def run_script(name, tmp_path, *args):
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=tmp_path,
                       capture_output=True, text=True, env=os.environ.copy())
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_fig2b_script_sweeps_fits_and_draws(tmp_path):
    out = run_script("fig2b_quick.py", tmp_path, "--cycles", "3", "10", "--points", "3")
    assert (tmp_path / "fig2b.png").stat().st_size > 10000
    assert "md: slope" in out and "ed: slope" in out


def test_temperature_profile_script_draws_both_engines(tmp_path):
    out = run_script("temperature_profile.py", tmp_path, "--cycles", "20", "60")
    assert (tmp_path / "temperature_profile.png").stat().st_size > 10000
    # Next to the vibrating plate the vertical temperature exceeds the horizontal one.
    for engine in ("md", "ed"):
        line = next(l for l in out.splitlines() if l.startswith(engine + ":"))
        assert float(line.split()[-1]) > 1.2, line


def test_animation_script_writes_a_gif(tmp_path):
    run_script("animate_bed.py", tmp_path, "--cycles", "1", "--frames-per-cycle", "4")
    gif = (tmp_path / "bed.gif").read_bytes()
    assert gif[:6] in (b"GIF87a", b"GIF89a")


def test_notebook_is_stripped_and_executes(tmp_path):
    nb = nbformat.read(EXAMPLES / "epsilon_study.ipynb", as_version=4)
    assert all(c.get("outputs", []) == [] and c.get("execution_count") is None
               for c in nb.cells if c.cell_type == "code"), "outputs must be stripped"
    os.environ["VIBROBED_EXAMPLE_CYCLES"] = "3,10"
    os.environ["VIBROBED_EXAMPLES"] = str(SOURCE / "examples")
    NotebookClient(nb, timeout=120, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = json.dumps(nb.cells[-1]["outputs"])
    assert "eps = 0.95" in text and "h_cm - h_cm0" in text
