"""Fig. 2(b) of Luding, Herrmann & Blumen (1994), quick version: h_cm - h_cm0 against the
plate's largest speed A0 omega for MD and ED (N = 50, L = 13 d0, f = 100 Hz, eps = 0.92),
with the fitted slope (the paper: 1.495 +- 0.009). Writes fig2b.png.

    python3 examples/python/fig2b_quick.py [--cycles 50 300] [--points 5] [--out fig2b.sweep]
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import vibrobed  # noqa: E402

args = argparse.ArgumentParser(description=__doc__.splitlines()[0])
args.add_argument("--cycles", nargs=2, type=int, default=[50, 300], metavar=("TRANSIENT", "MEASURED"))
args.add_argument("--points", type=int, default=5, help="values of alpha in [2, 50]")
args.add_argument("--out", default="fig2b.sweep", help="sweep directory (resumed if it exists)")
a = args.parse_args()

# The whole study: a base scenario, the axis, both engines; then the stored results and fits.
base = vibrobed.Scenario.load(pathlib.Path(__file__).parents[1] / "fig2b_n50_f100_alpha10.toml")
base.set({"run.transient_cycles": a.cycles[0], "run.measure_cycles": a.cycles[1]})
vibrobed.sweep({"base": base, "engines": ["md", "ed"],
                "vary": {"drive.acceleration": {"log": [2.0, 50.0], "count": a.points}}}, out=a.out)
runs = vibrobed.load_sweep(a.out)

fig, ax = plt.subplots(figsize=(5, 4), layout="constrained")
for engine, marker in (("md", "o"), ("ed", "x")):
    pick = runs["engine"] == engine
    ax.errorbar(runs["A0_omega"][pick], runs["delta_h"][pick], yerr=runs["delta_h_error"][pick],
                marker=marker, linestyle="none", label=engine.upper())
    fit = vibrobed.fit(a.out, where=f"engine = '{engine}' AND alpha > 1 AND delta_h > 0")
    print(f"{engine}: slope {fit['a']['value']:.3f} +- {fit['a']['error']:.3f} "
          f"({fit['quality']['n']} runs; paper 1.495 +- 0.009)")
ax.set(xscale="log", yscale="log", xlabel=r"$A_0\omega$ [m/s]", ylabel=r"$h_{cm} - h_{cm0}$ [m]",
       title="Fig. 2(b), quick: N = 50, f = 100 Hz")
ax.legend()
fig.savefig("fig2b.png", dpi=150)
print("fig2b.png")
