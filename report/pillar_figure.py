#!/usr/bin/python3
"""The figure of a pillar estimate (rockcreep run on a case with `structure: {type: pillar}`):
DIR/estimate.png from DIR/history.csv and DIR/summary.json. Top: the pillar's vertical shortening and the
outward bulge of its sides at mid-height (mm) against the time since the excavation started (days,
logarithmic); bottom: the depth from the sides of the damaged zone (D above the case's threshold) and of
the zone where viscoplastic flow is active (m), with the damaged volume fraction on a second axis. The
spalling onset (a point at the sides at critical damage) and the collapse are marked.
Exit status: 0 written, 2 bad input (a missing file), 1 failure."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from structure_run import read_run, save  # noqa: E402


def main(argv):
    got = read_run(argv, "pillar_figure.py")
    if isinstance(got, int):
        return got
    d, summary, rows = got
    t = [float(r["time_d"]) for r in rows]
    col = lambda k: [float(r[k]) for r in rows]  # noqa: E731
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    ax1.plot(t, col("shortening_mm"), label="vertical shortening")
    ax1.plot(t, col("bulge_mm"), label="bulge of the sides at mid-height")
    ax1.set_ylabel("displacement (mm)")
    s = summary["structure"]
    ax2.plot(t, col("damaged_depth_m"), label="damaged zone (D ≥ %g)" % s["damage_threshold"])
    ax2.plot(t, col("yielded_depth_m"), "--", label="viscoplastic flow active")
    ax2.set_ylabel("depth from the sides (m)")
    ax2.set_xlabel("time since the excavation started (days)")
    ax2.set_xscale("log")
    if t[-1] > 1:  # the first seconds of the excavation would take up half of a log axis
        ax2.set_xlim(max(t[0], 1e-2), t[-1] * 1.3)
    ax2.set_ylim(0, max(0.05, s["width_m"] / 2 * 1.05))
    ax3 = ax2.twinx()
    ax3.plot(t, [100 * x for x in col("damaged_fraction")], ":", color="tab:gray",
             label="damaged volume (%, right)")
    ax3.set_ylabel("damaged volume (% of the pillar)")
    ax3.set_ylim(0, 100)
    marks = [("spalling onset", summary.get("spalling_time_s"), "tab:red"),
             ("collapse", summary.get("collapse_time_s"), "black")]
    for text, when, color in marks:
        if when is None or when <= 0:
            continue
        for ax in (ax1, ax2):
            ax.axvline(when / 86400, color=color, lw=1, ls=":")
        ax1.text(when / 86400, ax1.get_ylim()[1], " " + text, color=color, va="top", fontsize=9)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
    ax1.legend(loc="upper left", fontsize=9)
    h2, l2 = ax2.get_legend_handles_labels()
    h3, l3 = ax3.get_legend_handles_labels()
    ax2.legend(h2 + h3, l2 + l3, loc="upper left", fontsize=9)
    ends = "bonded ends" if s["ends"] == "bonded" else f"platen friction {s['platen_friction']:g}"
    fig.suptitle(f"{summary['name']}: {s['shape']} pillar {s['width_m']:g} × {s['height_m']:g} m "
                 f"(w/h {s['width_to_height']:.2g}), {ends}\npillar stress "
                 f"{summary['pillar_stress_MPa']:.1f} MPa = {summary['pillar_stress_over_ucs']:.2f} UCS; "
                 f"material {summary['material']}; {summary['status']}", fontsize=10)
    fig.tight_layout()
    save(fig, d)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
