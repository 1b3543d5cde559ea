"""Density and granular temperature against height in the vibrated bed of Fig. 2(b) of Luding,
Herrmann & Blumen (1994) (N = 50, L = 13 d0, f = 100 Hz, alpha = 10, eps = 0.92), MD and ED
side by side: rho(h), and the horizontal and vertical temperatures T_h(h), T_z(h) at phase
zero. Writes temperature_profile.png.

    python3 examples/python/temperature_profile.py [--cycles 200 1000]
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vibrobed  # noqa: E402

args = argparse.ArgumentParser(description=__doc__.splitlines()[0])
args.add_argument("--cycles", nargs=2, type=int, default=[200, 1000], metavar=("TRANSIENT", "MEASURED"))
args.add_argument("--out", default="temperature_profile.png")
a = args.parse_args()

scenario = vibrobed.Scenario.load(pathlib.Path(__file__).parents[1] / "fig2b_n50_f100_alpha10.toml")
scenario.set({"run.transient_cycles": a.cycles[0], "run.measure_cycles": a.cycles[1],
              "run.samples_per_cycle": 4})
fig, (left, right) = plt.subplots(1, 2, figsize=(8, 4), sharey=True, layout="constrained")


def coarse(p, width):
    """The profile in slabs of `width` [m]: the density, and the temperatures weighted by it,
    over slabs where the density is at least 1% of its peak (the top bins are noisy)."""
    edges = np.arange(0.0, p["h"][-1] + width, width)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (p["h"] >= lo) & (p["h"] < hi) & ~np.isnan(p["T_z"])
        w = p["rho"][sel]
        if w.sum() == 0:
            continue
        out.append((0.5 * (lo + hi), w.mean(), np.average(p["T_h"][sel], weights=w),
                    np.average(p["T_z"][sel], weights=w)))
    h, rho, th, tz = map(np.array, zip(*out))
    keep = rho >= 0.01 * rho.max()
    return h[keep], rho[keep], th[keep], tz[keep]


top = 0.0
for engine, style in (("md", "-"), ("ed", "--")):
    s = scenario.copy()
    s.set({"engine": engine})
    if engine == "ed":  # hard beads: the TC model only guards against inelastic collapse
        s.set({"contact.contact_time": 2.2e-6})
    h, rho, th, tz = coarse(vibrobed.run(s, progress=False).profile, 1e-3)
    top = max(top, h[-1])
    left.plot(rho, 1e3 * h, style, color="k", label=engine.upper())
    right.plot(th, 1e3 * h, style, color="C0", label=f"{engine.upper()} $T_h$")
    right.plot(tz, 1e3 * h, style, color="C3", label=f"{engine.upper()} $T_z$")
    print(f"{engine}: T_z/T_h in the lowest millimetre {tz[0] / th[0]:.2f}")
left.set_ylim(0.0, 1e3 * top + 1.0)
left.set(xlabel=r"$\rho$ [1/m] (1 mm slabs)", ylabel="h [mm]", title="density at phase zero")
right.set(xlabel="T [J]", title="temperature at phase zero")
left.legend()
right.legend(fontsize="small")
fig.suptitle(r"Fig. 2(b) bed, $\alpha$ = 10: N = 50, f = 100 Hz, $\varepsilon$ = 0.92")
fig.savefig(a.out, dpi=120)
print(f"wrote {a.out}")
