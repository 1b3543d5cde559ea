#!/usr/bin/env python3
"""Draws one vibrobed figure from a JSON description (written by `vibrobed paper` and
`vibrobed plot`): matplotlib only draws, every number comes from the JSON.

Usage: plot_figure.py FIGURE.json OUT_BASENAME   -> OUT_BASENAME.png and OUT_BASENAME.svg

JSON: {"title": str, "panels": [panel, ...], "columns": int (optional),
       "width", "height": inches (optional), "width_ratios": [...] (optional, per column)}
panel: {"title", "xlabel", "ylabel", "xscale": "linear"|"log", "yscale": ...,
        "legend": a matplotlib location, "outside" (below the axes) or "none",
        "series": [{"label", "x": [...], "y": [...], "yerr": [...] (optional; null = unknown),
                    "marker": "o", "filled": bool, "connect": bool, "size": points}],
        "lines":  [{"label", "x": [...], "y": [...], "style": "-"|"--"|":"}],
        "discs":  {"x": [...], "z": [...], "r": [...], "width": L,
                   "height": top of the view [m] (optional; shared by panels to keep one scale),
                   "plate": z0 (optional, default 0)} (a snapshot panel)}
Labels may use matplotlib's mathtext ($...$).
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

plt.rcParams.update({
    "font.size": 9,
    "axes.titlesize": 9,
    "axes.labelsize": 9,
    "legend.fontsize": 7,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "savefig.dpi": 200,
})


def numbers(values):
    """JSON null (an unknown value) becomes NaN, which matplotlib leaves out."""
    return [math.nan if v is None else v for v in values]


def draw_discs(ax, d):
    circles = [Circle((x, z), r) for x, z, r in zip(d["x"], d["z"], d["r"])]
    ax.add_collection(PatchCollection(circles, facecolor="0.35", edgecolor="k", linewidth=0.3))
    top = d.get("height") or max([z + r for z, r in zip(d["z"], d["r"])] + [0.0])
    plate = d.get("plate", 0.0)
    ax.axhline(plate, color="k", linewidth=2)
    ax.set_xlim(0, d["width"])
    ax.set_ylim(min(plate, 0.0) - 0.02 * top, top * 1.02)
    ax.set_aspect("equal")
    ax.set_xticks([])
    # One height scale (in mm) on every snapshot panel.
    ax.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{1e3 * v:g}"))
    ax.set_ylabel("z [mm]")


def draw_panel(ax, p):
    if "discs" in p:
        draw_discs(ax, p["discs"])
    for s in p.get("series", []):
        marker = s.get("marker", "o")
        face = None if s.get("filled", True) else "none"
        kw = dict(marker=marker, linestyle="-" if s.get("connect") else "none", label=s.get("label"),
                  markersize=s.get("size", 5), linewidth=1.0)
        if face is not None:
            kw["markerfacecolor"] = face
        if s.get("yerr"):
            ax.errorbar(s["x"], s["y"], yerr=numbers(s["yerr"]), capsize=2, elinewidth=0.8, **kw)
        else:
            ax.plot(s["x"], s["y"], **kw)
    for line in p.get("lines", []):
        ax.plot(line["x"], line["y"], line.get("style", "-"), color=line.get("color", "k"),
                label=line.get("label"), linewidth=1.0)
    if "discs" not in p:  # (setting a scale would reset the snapshot's axis formatters)
        ax.set_xscale(p.get("xscale", "linear"))
        ax.set_yscale(p.get("yscale", "linear"))
    if p.get("xlabel"):
        ax.set_xlabel(p["xlabel"])
    if p.get("ylabel"):
        ax.set_ylabel(p["ylabel"])
    if p.get("title"):
        ax.set_title(p["title"], loc="left")
    where = p.get("legend", "best")
    if (p.get("series") or p.get("lines")) and where != "none":
        if where == "outside":
            # Below the axes, in two columns: never on top of a point.
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
        else:
            ax.legend(loc=where, framealpha=0.8)


def main():
    spec = json.load(open(sys.argv[1]))
    out = sys.argv[2]
    panels = spec["panels"]
    cols = spec.get("columns", len(panels))
    rows = (len(panels) + cols - 1) // cols
    width = spec.get("width", 4.2 * cols)
    height = spec.get("height", 3.6 * rows)
    # Constrained layout keeps titles, labels and legends (also those below the axes) apart.
    fig, axes = plt.subplots(rows, cols, figsize=(width, height), squeeze=False,
                             layout="constrained",
                             gridspec_kw={"width_ratios": spec.get("width_ratios")})
    for k, p in enumerate(panels):
        draw_panel(axes[k // cols][k % cols], p)
    for k in range(len(panels), rows * cols):
        axes[k // cols][k % cols].axis("off")
    if spec.get("title"):
        fig.suptitle(spec["title"], fontsize=10)
    fig.savefig(out + ".png")
    fig.savefig(out + ".svg")


if __name__ == "__main__":
    main()
