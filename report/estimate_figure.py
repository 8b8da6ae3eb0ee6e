#!/usr/bin/python3
"""The figure of a structure estimate (rockcreep run on a case with `structure:`): DIR/estimate.png from
DIR/history.csv and DIR/summary.json. Top: inward radial convergence of each wall point (mm) against the
time since the excavation started (days, logarithmic); bottom: the depth of the damaged zone (D above
the case's threshold) and of the zone where viscoplastic flow is active (m from the wall). The spalling
onset (a wall point at critical damage) is marked on both. A structure of type mesh (a gmsh file): the
convergence of each monitored point (towards the opening, along the wall's normal) and the damaged and
yielded area of the section (m², per metre along the axis) or volume (m³) of a 3D model.
Exit status: 0 written, 2 bad input (a missing file), 1 failure."""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from structure_run import read_run, save  # noqa: E402


def main(argv):
    got = read_run(argv, "estimate_figure.py")
    if isinstance(got, int):
        return got
    d, summary, rows = got
    t = [float(r["time_d"]) for r in rows]
    points = [k[len("convergence_"):-len("_mm")] for k in rows[0] if k.startswith("convergence_")]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    for p in points:
        ax1.plot(t, [float(r[f"convergence_{p}_mm"]) for r in rows], label=p)
    s = summary["structure"]
    mesh = s["type"] == "mesh"
    ax1.set_ylabel("wall convergence, inward (mm)")
    label = "damaged zone (D ≥ %g)" % s["damage_threshold"]
    if mesh:
        measure = "volume_m3" if s["dimension"] == 3 else "area_m2"
        ax2.plot(t, [float(r[f"damaged_{measure}"]) for r in rows], label=label)
        ax2.plot(t, [float(r[f"yielded_{measure}"]) for r in rows], "--", label="viscoplastic flow active")
        ax2.set_ylabel("volume of the model (m³)" if s["dimension"] == 3 else "area of the modelled section (m²)")
    else:
        ax2.plot(t, [float(r["damaged_depth_m"]) for r in rows], label=label)
        ax2.plot(t, [float(r["yielded_depth_m"]) for r in rows], "--", label="viscoplastic flow active")
        ax2.set_ylabel("depth from the wall (m)")
    ax2.set_xlabel("time since the excavation started (days)")
    ax2.set_xscale("log")
    spall = summary.get("spalling_time_s")
    if spall is not None:
        for ax in (ax1, ax2):
            ax.axvline(spall / 86400, color="tab:red", lw=1, ls=":")
        ax1.text(spall / 86400, ax1.get_ylim()[1], " spalling onset", color="tab:red", va="top", fontsize=9)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper left", fontsize=9)
    ins = summary["in_situ_MPa"]
    stresses = f"σv {ins['sigma_v']:g}, σH {ins['sigma_H']:g}, σh {ins['sigma_h']:g} MPa"
    if mesh:
        kind = "3D model" if s["dimension"] == 3 else "section"
        fig.suptitle(f"{summary['name']}: {s['axis']} opening, {kind} from {os.path.basename(s['mesh_file'])}; "
                     f"{stresses}\nmaterial {summary['material']}, UCS {summary['reference_ucs_MPa']:g} MPa",
                     fontsize=10)
    else:
        fig.suptitle(f"{summary['name']}: {s['axis']} opening, a = {s['radius_m']:g} m; {stresses}\n"
                     f"elastic wall hoop stress {summary['elastic_wall_hoop_stress_MPa']:.1f} MPa = "
                     f"{summary['hoop_stress_over_ucs']:.2f} UCS; material {summary['material']}", fontsize=10)
    fig.tight_layout()
    save(fig, d)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
