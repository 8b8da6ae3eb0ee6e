#!/usr/bin/python3
"""The figure of a paired run (rockcreep pair): DIR/comparison.png from DIR/dem, DIR/fem and
DIR/comparison.json. Axial, lateral and volumetric strain against time for both engines (rock-mechanics
signs: shortening and compaction positive, dilation negative; DEM in creep time), and the damage of
each hold against t/T: the DEM's broken-bond fraction and the FEM's mean damage.
Exit status: 0 written, 2 bad input (a missing file), 1 failure."""
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def table(path, group, time_key):
    with h5py.File(path, "r") as f:
        g = f[group]
        return {k: g[k][:] for k in g.keys()}, time_key


def main(argv):
    if len(argv) != 2:
        print("usage: pair_figure.py DIR", file=sys.stderr)
        return 2
    d = argv[1]
    need = [os.path.join(d, "dem", "histories.h5"), os.path.join(d, "fem", "histories.h5"),
            os.path.join(d, "comparison.json")]
    for p in need:
        if not os.path.isfile(p):
            print("pair_figure.py: no %s" % p, file=sys.stderr)
            return 2
    dem, _ = table(need[0], "dem", "creep_time")
    fem, _ = table(need[1], "fem", "time")
    with open(need[2]) as f:
        cmp = json.load(f)
    t_dem, t_fem = dem["creep_time"], fem["time"]
    tmax = max(t_dem.max() if len(t_dem) else 0, t_fem.max() if len(t_fem) else 0)
    unit, scale = next((u, s) for u, s in (("yr", 3.15576e7), ("d", 86400.0), ("h", 3600.0), ("s", 1.0))
                       if tmax >= 2 * s or s == 1.0)
    # A DEM collapse: a failed run's samples at its final creep time (equilibrium lost; creep time stands
    # still). They are drawn, but the scales are set by the creep before them.
    n = len(t_dem)
    collapse = [False] * n
    if n > 1 and cmp.get("dem_status") == "failed":
        collapse = [t == t_dem[-1] for t in t_dem]
    any_collapse = any(collapse)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    panels = [("axial_strain", "axial strain (%)"), ("lateral_strain", "lateral strain (%)"),
              ("volumetric_strain", "volumetric strain (%)")]
    for ax, (key, label) in zip(axes.flat, panels):
        ax.plot(t_dem / scale, 100 * dem[key], "-", color="tab:blue", lw=1.4, label="DEM (creep time)")
        ax.plot(t_fem / scale, 100 * fem[key], "--", color="tab:red", lw=1.4, label="FEM")
        kept = [100 * v for v, c in zip(dem[key], collapse) if not c] + [100 * v for v in fem[key]]
        if kept and any_collapse:
            lo, hi = min(kept), max(kept)
            pad = 0.08 * (hi - lo) if hi > lo else 0.01
            ax.set_ylim(lo - pad, hi + pad)
            ax.text(0.98, 0.02, "DEM collapse at t_f: off scale", transform=ax.transAxes, ha="right",
                    va="bottom", fontsize=7, color="tab:blue")
        ax.set_xlabel("time (%s)" % unit)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    ax = axes[1, 1]
    if cmp["holds"]:
        h = cmp["holds"][-1]
        x = h["damage"]["t_over_duration"]
        ax.plot(x, h["damage"]["dem_broken_bond_fraction"], "o-", color="tab:blue", ms=3,
                label="DEM broken-bond fraction")
        ax.set_ylabel("DEM broken-bond fraction since the hold's start", color="tab:blue")
        ax2 = ax.twinx()
        ax2.plot(x, h["damage"]["fem_mean_damage"], "s--", color="tab:red", ms=3, label="FEM mean damage")
        ax2.set_ylabel("FEM mean damage since the hold's start", color="tab:red")
        ax.set_xlabel("t / T of the hold '%s' (T: each engine's t_f, or the hold's duration)" % h["name"])
        lines = ax.get_lines() + ax2.get_lines()
        ax.legend(lines, [l.get_label() for l in lines], loc="upper left", fontsize=8)
        ratio = h.get("time_to_failure_ratio")
        title = "t_f FEM/DEM %.2f" % ratio if ratio is not None else "no t_f ratio (a hold did not fail)"
        ax.set_title(title, fontsize=10)
    else:
        ax.text(0.5, 0.5, "no hold stage", ha="center", va="center", transform=ax.transAxes)
    ax.grid(alpha=0.3)
    fig.suptitle("%s: DEM and FEM on the same case" % cmp["case"])
    fig.tight_layout()
    out = os.path.join(d, "comparison.png")
    tmp = out + ".part"
    with open(tmp, "wb") as f:
        fig.savefig(f, format="png", dpi=110)
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except (OSError, KeyError, ValueError) as e:
        print("pair_figure.py: %s" % e, file=sys.stderr)
        sys.exit(1)
