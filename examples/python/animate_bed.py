"""An animation of a vibrated bed: an Engine stepped by hand, drawn with matplotlib
(Agg backend) and written as an animated GIF with PillowWriter. Writes bed.gif.

    python3 examples/python/animate_bed.py [--cycles 3] [--frames-per-cycle 12] [--out bed.gif]
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

import vibrobed  # noqa: E402

args = argparse.ArgumentParser(description=__doc__.splitlines()[0])
args.add_argument("--cycles", type=int, default=3, help="plate cycles to show (after 20 to settle)")
args.add_argument("--frames-per-cycle", type=int, default=12)
args.add_argument("--out", default="bed.gif")
a = args.parse_args()

scenario = vibrobed.Scenario.load(pathlib.Path(__file__).parents[1] / "fig5_n50_f40_alpha10.toml")
engine = vibrobed.Engine(scenario)
T = engine.period
engine.advance_to(20 * T)  # let the bed fluidise
width = scenario.resolved()["box"]["width"]

fig, ax = plt.subplots(figsize=(3, 6), layout="constrained")
ax.set(xlim=(0, width), ylim=(-0.003, 0.04), aspect="equal", xlabel="x [m]", ylabel="z [m]")
plate = ax.axhline(0.0, color="k", linewidth=3)
s = engine.snapshot()
discs = EllipseCollection(s.diameters, s.diameters, 0, units="xy", offsets=s.positions,
                          offset_transform=ax.transData, facecolor="0.4", edgecolor="k")
ax.add_collection(discs)
title = ax.set_title("")


def frame(k):
    engine.advance_to(20 * T + k * T / a.frames_per_cycle)
    snap = engine.snapshot()
    discs.set_offsets(snap.positions)
    plate.set_ydata([snap.plate_position] * 2)
    title.set_text(f"t = {snap.time:.3f} s, h_cm = {1e3 * vibrobed.h_cm(snap):.1f} mm")
    return discs, plate, title


animation = FuncAnimation(fig, frame, frames=a.cycles * a.frames_per_cycle, blit=False)
animation.save(a.out, writer=PillowWriter(fps=a.frames_per_cycle))
print(a.out)
