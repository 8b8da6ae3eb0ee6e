"""The report's figures, after the seed's (Xu et al. 2024). Each function draws one figure from the runs it
needs, saves it under the report's figures/ folder and returns (file name, caption), or None when the
study holds no run of that kind."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from runs import group_by  # noqa: E402

MPA = 1e6
HOUR = 3600.0
TENSILE, SHEAR = "#d62728", "#2ca02c"  # the seed's colours: red tensile, green shear


def _save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figures", name), dpi=110)
    plt.close(fig)
    return name


def _one_per_level(runs):
    """One run per stress level (the lowest seed), sorted by level."""
    out = {}
    for r in sorted(runs, key=lambda r: (round(r.level, 3), r.seed)):
        out.setdefault(round(r.level, 3), r)
    return [out[k] for k in sorted(out)]


def _pct(r):
    return f"{100 * r.level:.0f}% UCS"


def _strains(ax, t, h, color, axial_label, lateral_label=None):
    """Axial (solid) and lateral expansion (dashed) strain in 10^-3 against t."""
    ax.plot(t, 1e3 * h["axial_strain"], color=color, label=axial_label)
    ax.plot(t, -1e3 * h["lateral_strain"], color=color, ls="--", label=lateral_label)


def _style(ax, xlabel, ylabel, title, log_x=False, legend=7):
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=legend)


def _time_axis(t):
    """Seconds, hours or days, whichever reads best for the longest span."""
    span = max(t) if len(t) else 1.0
    if span > 5 * 86400:
        return 86400.0, "d"
    if span > 5 * HOUR:
        return HOUR, "h"
    return 1.0, "s"


def rate(t, y, points=12):
    """Strain rate from a sampled history: a least-squares slope over a sliding window of samples."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    n = len(t)
    if n < 3:
        return np.array([]), np.array([])
    w = max(2, min(points, n // 4 or 2))
    tc, r = [], []
    for i in range(0, n - w):
        tt, yy = t[i:i + w + 1], y[i:i + w + 1]
        if tt[-1] - tt[0] <= 0:
            continue
        a = np.polyfit(tt - tt[0], yy, 1)[0]
        tc.append(0.5 * (tt[0] + tt[-1]))
        r.append(abs(a))
    return np.array(tc), np.array(r)


# ---- strength -----------------------------------------------------------------------------------------

def fig05a_stress_strain(runs, out, lab):
    ucs = sorted([r for r in runs if r.kind == "strength" and r.confinement == 0], key=lambda r: r.seed)
    if not ucs:
        return None
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, r in enumerate(ucs[:5]):
        h = r.history()
        c = f"C{i}"
        ax.plot(1e3 * h["axial_strain"], h["axial_stress"] / MPA, color=c, label=f"axial, seed {r.seed}")
        ax.plot(1e3 * h["lateral_strain"], h["axial_stress"] / MPA, color=c, ls="--",
                label=f"lateral, seed {r.seed}")
    if lab.get("ucs"):
        ax.axhline(lab["ucs"] / MPA, color="k", lw=0.8, ls=":", label=f"lab UCS {lab['ucs'] / MPA:.2f} MPa")
    if lab.get("youngs_modulus"):
        e = np.linspace(0, 0.6 * lab["ucs"] / lab["youngs_modulus"], 10)
        ax.plot(1e3 * e, lab["youngs_modulus"] * e / MPA, color="k", lw=1.5, alpha=0.6,
                label=f"lab E {lab['youngs_modulus'] / 1e9:.1f} GPa (slope)")
    ax.set_xlabel("strain (10$^{-3}$; axial + compression, lateral − expansion)")
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title("Uniaxial compression (seed Fig. 5a)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    return _save(fig, out, "fig05a_uniaxial_stress_strain.png"), \
        "Uniaxial compression: axial stress against axial (solid) and lateral (dashed) strain, beside the " \
        "lab UCS and modulus (seed Fig. 5a)."


def fig06_triaxial(runs, out):
    tri = [r for r in runs if r.kind == "strength"]
    by = group_by(tri, lambda r: round(r.confinement / MPA, 3))
    if len(by) < 2:
        return None
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, p in enumerate(sorted(by)):
        r = min(by[p], key=lambda r: r.seed)
        h = r.history()
        m = h["stage"] == max(h["stage"])
        ax.plot(1e3 * h["axial_strain"][m], (h["axial_stress"][m] - h["confining_stress"][m]) / MPA,
                color=plt.cm.viridis(i / max(1, len(by) - 1)), label=f"σ3 = {p:g} MPa")
    ax.set_xlabel("axial strain (10$^{-3}$)")
    ax.set_ylabel("differential stress σ1 − σ3 (MPa)")
    ax.set_title("Compression at different confining pressures (seed Fig. 6)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out, "fig06_triaxial_stress_strain.png"), \
        "Differential stress against axial strain at each confining pressure (seed Fig. 6)."


def fit_mohr_coulomb(s3, s1):
    """sigma1 = C0 + q sigma3 by least squares: (C0, q, friction angle in degrees, cohesion)."""
    s3, s1 = np.asarray(s3, float), np.asarray(s1, float)
    if len(s3) < 2 or np.ptp(s3) == 0:
        return None
    q, c0 = np.polyfit(s3, s1, 1)
    if q <= 1:
        return None
    sphi = (q - 1) / (q + 1)
    phi = np.arcsin(sphi)
    return c0, q, np.degrees(phi), c0 * (1 - sphi) / (2 * np.cos(phi))


def peaks(runs):
    """(sigma3, mean sigma1 peak, sd) per confinement, from the strength runs."""
    tri = [r for r in runs if r.kind == "strength"]
    by = group_by(tri, lambda r: round(r.confinement, 0))
    rows = []
    for p in sorted(by):
        v = [r.value("peak_axial_stress_pa", 0) or r.value("ucs_pa", 0) for r in by[p]]
        v = [x for x in v if x > 0]
        if v:
            rows.append((p, float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0, len(v)))
    return rows


def fig07_envelope(runs, out, lab):
    rows = peaks(runs)
    if len(rows) < 2:
        return None
    s3 = np.array([r[0] for r in rows]) / MPA
    s1 = np.array([r[1] for r in rows]) / MPA
    sd = np.array([r[2] for r in rows]) / MPA
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
    ax = axs[0]
    ax.errorbar(s3, s1, yerr=sd, fmt="o", color="C3", capsize=3, label="rockcreep DEM (mean ± sd)")
    fit = fit_mohr_coulomb(s3, s1)
    if fit:
        x = np.linspace(0, s3.max() * 1.05, 20)
        ax.plot(x, fit[0] + fit[1] * x, color="C3", lw=1,
                label=f"Mohr–Coulomb fit: φ = {fit[2]:.1f}°, c = {fit[3]:.1f} MPa")
    if lab.get("ucs"):
        ax.plot([0], [lab["ucs"] / MPA], "ks", label="lab UCS (seed §3.2)")
    ax.set_xlabel("confining pressure σ3 (MPa)")
    ax.set_ylabel("peak axial stress σ1 (MPa)")
    ax.set_title("Strength against confinement (seed Fig. 7)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    # Normalised by each set's own UCS (intercept of its linear fit where it has no uniaxial test).
    ax = axs[1]
    ucs = s1[0] if s3[0] == 0 else (fit[0] if fit else s1[0])
    ax.plot(s3 / ucs, s1 / ucs, "o-", color="C3", label="rockcreep DEM")
    for name, (l3, l1), mk in (("Berea (Bernabé & Brace 1990)", lab.get("berea", ([], [])), "^"),
                               ("Darley Dale (Murrell, digitised)", lab.get("darley_dale", ([], [])), "v")):
        if len(l3) < 2:
            continue
        f = fit_mohr_coulomb(l3, l1)
        if not f:
            continue
        ax.plot(np.asarray(l3) / f[0], np.asarray(l1) / f[0], mk, mfc="none",
                label=f"{name}: φ = {f[2]:.0f}°, C0 = {f[0]:.0f} MPa (fit)")
    ax.set_xlabel("σ3 / UCS")
    ax.set_ylabel("σ1 / UCS")
    ax.set_xlim(left=0, right=max(1.2, 1.05 * (s3 / ucs).max()))
    ax.set_ylim(bottom=0, top=max(5.0, 1.1 * (s1 / ucs).max()))
    ax.set_title("Envelope normalised by UCS, beside lab sandstones")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, out, "fig07_strength_envelope.png"), \
        "Peak axial stress against confinement with its Mohr–Coulomb fit (seed Fig. 7), and the envelope " \
        "normalised by UCS beside Berea and Darley Dale sandstone (effective stresses; each lab set " \
        "normalised by the intercept of its own linear fit)."


# ---- single-stage creep ---------------------------------------------------------------------------------

def fig04_psc_sensitivity(runs, out, table1):
    psc = [r for r in runs if r.kind == "psc_sensitivity" and r.time_to_failure]
    if not psc:
        return None
    fig, axs = plt.subplots(1, 3, figsize=(12, 4))
    labels = ("β1 (10$^{-15}$ m/s)", "β2", "σa (MPa)")
    scale = (1e-15, 1.0, MPA)
    # The base scheme: each parameter's most common value among the runs (Table 1 varies one at a time).
    base = []
    for k in range(3):
        vals = [round(r.psc[k], 20) for r in psc]
        base.append(max(set(vals), key=vals.count))
    for j, ax in enumerate(axs):
        xs, ys = [], []
        for r in psc:
            others = [k for k in range(3) if k != j]
            if all(np.isclose(r.psc[k], base[k], rtol=1e-6) for k in others):
                xs.append(r.psc[j] / scale[j])
                ys.append(r.time_to_failure)
        if xs:
            o = np.argsort(xs)
            ax.plot(np.array(xs)[o], np.array(ys)[o], "o-", color="C0")
        ax.set_yscale("log")
        ax.set_xlabel(labels[j])
        ax.set_ylabel("time to failure t_f (s)")
        ax.grid(alpha=0.3, which="both")
    fig.suptitle("PSC parameter sensitivity at 70% UCS (seed Table 1, Fig. 4)")
    return _save(fig, out, "fig04_psc_sensitivity.png"), \
        "Time to failure at 70% of UCS as one PSC parameter varies and the other two stay at the base " \
        "scheme (seed Table 1 and Fig. 4)."


def fig09_creep_curves(runs, out):
    cr = _one_per_level([r for r in runs if r.kind == "creep"])
    if not cr:
        return None
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    unit, uname = _time_axis([r.hold()["t"][-1] for r in cr if r.hold() is not None])
    for i, r in enumerate(cr):
        h = r.hold_positive()
        if h is None:
            continue
        c = plt.cm.plasma(i / max(1, len(cr) - 1) * 0.85)
        end = "" if r.failed else f" ({r.status})"
        axs[0].plot(h["t"] / unit, 1e3 * h["axial_strain"], color=c, label=_pct(r) + end)
        axs[1].plot(h["t"] / unit, -1e3 * h["lateral_strain"], color=c, label=_pct(r) + end)
    for ax, what in zip(axs, ("axial strain (10$^{-3}$)", "lateral strain, expansion (10$^{-3}$)")):
        ax.set_xscale("log")
        ax.set_xlabel(f"creep time ({uname}, log scale)")
        ax.set_ylabel(what)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axs[0].set_title("(a) axial creep curves (seed Fig. 9a)")
    axs[1].set_title("(b) lateral creep curves (seed Fig. 9b)")
    return _save(fig, out, "fig09_creep_curves.png"), \
        "Axial and lateral strain during the hold at each stress level (seed Fig. 9); time on a log axis, " \
        "as failure times span decades."


def fig10_rate_histories(runs, out):
    cr = [r for r in _one_per_level([r for r in runs if r.kind == "creep"]) if r.failed]
    if not cr:
        return None
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    for i, r in enumerate(cr):
        h = r.hold()
        if h is None:
            continue
        c = plt.cm.plasma(i / max(1, len(cr) - 1) * 0.85)
        tf = r.time_to_failure or h["t"][-1]
        keep = h["t"] < tf  # before the collapse, which takes no creep time
        for ax, col in zip(axs, ("axial_strain", "lateral_strain")):
            t, v = rate(h["t"][keep], h[col][keep])
            if len(t):
                ax.plot(t / tf, v, color=c, label=f"{_pct(r)} (t_f {tf:.3g} s)")
    for ax, what in zip(axs, ("axial", "lateral")):
        ax.set_yscale("log")
        ax.set_xlabel("normalised creep time t / t_f")
        ax.set_ylabel(f"{what} creep strain rate (1/s)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axs[0].set_title("(a) axial strain rate (seed Fig. 10a)")
    axs[1].set_title("(b) lateral strain rate (seed Fig. 10b)")
    return _save(fig, out, "fig10_creep_rate_histories.png"), \
        "Creep strain rates through the hold of each level that failed, against t/t_f: decelerating, " \
        "secondary and accelerating creep (seed Fig. 10)."


def creep_rate_rows(runs):
    """Per level: geometric-mean secondary axial and lateral rates over seeds, runs, failures, t_f."""
    by = group_by([r for r in runs if r.kind == "creep"], lambda r: round(r.level, 3))
    rows = []
    for lvl in sorted(by):
        rs = by[lvl]
        ax = [r.value("secondary_axial_strain_rate_per_s", 0) for r in rs]
        la = [r.value("secondary_lateral_strain_rate_per_s", 0) for r in rs]
        tf = [r.time_to_failure for r in rs if r.time_to_failure]
        g = lambda v: float(np.exp(np.mean(np.log([x for x in v if x > 0])))) if any(x > 0 for x in v) else None
        rows.append({"level": lvl, "runs": rs, "axial": g(ax), "lateral": g(la), "failed": sum(r.failed for r in rs),
                     "n": len(rs), "tf": tf})
    return rows


def fig11_rates_vs_stress(runs, out, seed_rates):
    rows = [r for r in creep_rate_rows(runs) if r["axial"]]
    if len(rows) < 2:
        return None
    fig, ax = plt.subplots(figsize=(7, 4.5))
    lv = np.array([100 * r["level"] for r in rows])
    ax.semilogy(lv, [r["axial"] for r in rows], "o-", color="C0", label="axial, rockcreep")
    ax.semilogy(lv, [r["lateral"] or np.nan for r in rows], "s-", color="C1", label="lateral, rockcreep")
    if seed_rates:
        sl = sorted(seed_rates)
        ax.semilogy([100 * l for l in sl], [seed_rates[l][0] for l in sl], "o--", mfc="none", color="C0",
                    label="axial, seed DEM")
        ax.semilogy([100 * l for l in sl], [seed_rates[l][1] for l in sl], "s--", mfc="none", color="C1",
                    label="lateral, seed DEM")
    ax.set_xlabel("axial stress (% of UCS)")
    ax.set_ylabel("secondary creep strain rate (1/s)")
    ax.set_title("Creep strain rate against stress level (seed Fig. 11)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return _save(fig, out, "fig11_rates_vs_stress.png"), \
        "Secondary (minimum-window) axial and lateral creep rates against stress level, geometric means " \
        "over seeds, beside the seed's DEM rates (seed Fig. 11)."


def fig12_volumetric(runs, out):
    cr = _one_per_level([r for r in runs if r.kind == "creep"])
    if not cr:
        return None
    fig, ax = plt.subplots(figsize=(7, 4.5))
    unit, uname = _time_axis([r.hold()["t"][-1] for r in cr if r.hold() is not None])
    for i, r in enumerate(cr):
        h = r.hold_positive()
        if h is None:
            continue
        ax.plot(h["t"] / unit, 1e3 * h["volumetric_strain"], color=plt.cm.plasma(i / max(1, len(cr) - 1) * 0.85),
                label=_pct(r))
    ax.set_xscale("log")
    ax.set_xlabel(f"creep time ({uname}, log scale)")
    ax.set_ylabel("volumetric strain (10$^{-3}$, + compaction)")
    ax.set_title("Volumetric strain during creep (seed Fig. 12)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out, "fig12_volumetric_strain.png"), \
        "Volumetric strain (positive: compaction) through the hold at each level (seed Fig. 12)."


def fig13_cracks_normalised(runs, out):
    cr = [r for r in _one_per_level([r for r in runs if r.kind == "creep"]) if r.summary.get("crack_growth")]
    if not cr:
        return None
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, r in enumerate(cr):
        g = r.summary["crack_growth"][:-1]  # the last point adds the collapse at t_f
        ax.plot([p["t_over_tf"] for p in g], [p["tensile"] + p["shear"] for p in g], "o-", ms=3,
                color=plt.cm.plasma(i / max(1, len(cr) - 1) * 0.85), label=_pct(r))
    ax.set_xlabel("normalised creep time t / t_f")
    ax.set_ylabel("microcracks formed in the hold")
    ax.set_title("Microcracks against normalised time (seed Fig. 13)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out, "fig13_cracks_normalised_time.png"), \
        "Microcracks formed in the hold up to the collapse, against t/t_f, per level (seed Fig. 13)."


def fig14_cracks_by_mode(runs, out):
    cr = [r for r in _one_per_level([r for r in runs if r.kind == "creep"]) if r.failed]
    if not cr:
        return None
    n = len(cr)
    fig, axs = plt.subplots(1, n, figsize=(3.2 * n + 1, 3.8), squeeze=False)
    for ax, r in zip(axs[0], cr):
        h = r.hold()
        tf = r.time_to_failure
        c0t, c0s = h["cracks_tensile"][0], h["cracks_shear"][0]
        keep = h["t"] < tf
        t = h["t"][keep] / tf
        ten, she = h["cracks_tensile"][keep] - c0t, h["cracks_shear"][keep] - c0s
        ax.plot(t, ten, color=TENSILE, label="tensile")
        ax.plot(t, she, color=SHEAR, label="shear")
        ax.plot(t, ten + she, color="k", label="total")
        ax.set_title(_pct(r), fontsize=10)
        ax.set_xlabel("t / t_f")
        ax.grid(alpha=0.3)
    axs[0][0].set_ylabel("microcracks in the hold (before the collapse)")
    axs[0][0].legend(fontsize=8)
    fig.suptitle("Microcracks by mode during creep (seed Fig. 14)")
    return _save(fig, out, "fig14_cracks_by_mode.png"), \
        "Tensile, shear and total microcracks formed during the hold up to t_f, per level (seed Fig. 14)."


def _crack_scatter(ax, r, title):
    c = r.cracks()
    if not c or not len(c.get("x", [])):
        ax.set_title(title + " (no cracks)", fontsize=9)
        return
    ten = c["mode"] == 0
    for m, col, lab in ((ten, TENSILE, "tensile"), (~ten, SHEAR, "shear")):
        ax.scatter(1e3 * c["x"][m], 1e3 * c["y"][m], 1e3 * c["z"][m], s=2, c=col, label=lab, depthshade=False)
    ax.set_title(f"{title}\n{int(ten.sum())} tensile, {int((~ten).sum())} shear", fontsize=9)
    ax.set_xlabel("x (mm)", fontsize=7)
    ax.set_ylabel("y (mm)", fontsize=7)
    ax.set_zlabel("z (mm)", fontsize=7)
    ax.tick_params(labelsize=6)
    try:
        ax.set_box_aspect((1, 1, 2))
    except AttributeError:
        pass


def _crack_figure(items, out, name, title):
    n = len(items)
    fig = plt.figure(figsize=(3.0 * n + 0.5, 5.2))
    for i, (r, t) in enumerate(items):
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        _crack_scatter(ax, r, t)
    fig.legend(*fig.axes[0].get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=9, markerscale=4)
    fig.suptitle(title)
    return _save(fig, out, name)


def fig15_crack_maps(runs, out):
    failed = [r for r in _one_per_level([r for r in runs if r.kind == "creep"]) if r.failed]
    cr = [r for r in failed if r.level >= 0.695] or failed  # the seed maps 70 to 90%
    if not cr:
        return None
    return _crack_figure([(r, _pct(r)) for r in cr], out, "fig15_crack_maps_creep.png",
                         "Microcracks at the end of uniaxial creep (seed Fig. 15)"), \
        "Every microcrack of the run (genesis, ramp, hold and collapse) at its position, red tensile, green " \
        "shear, for each level from 70% that failed (seed Fig. 15)."


# ---- multistage -----------------------------------------------------------------------------------------

def _multistage(runs):
    step = sorted([r for r in runs if r.kind == "multistage_step"], key=lambda r: r.seed)
    lu = sorted([r for r in runs if r.kind == "load_unload"], key=lambda r: r.seed)
    return (step[0] if step else None), (lu[0] if lu else None)


def _run_time(h):
    """Creep time (h): holds advance it; ramps and unloads take mechanical time only."""
    return h["creep_time"] / HOUR


def fig16_17_multistage(runs, out):
    step, lu = _multistage(runs)
    items = [(r, t) for r, t in ((step, "step loading"), (lu, "loading–unloading")) if r]
    if not items:
        return None
    fig, axs = plt.subplots(2, len(items), figsize=(6 * len(items), 7), squeeze=False)
    for j, (r, t) in enumerate(items):
        h = r.history()
        ax = axs[0][j]
        ax.plot(_run_time(h), h["axial_stress"] / MPA, color="k")
        ax.set_ylabel("axial stress (MPa)")
        ax.set_title(f"({'ab'[j]}) {t}: stress path (seed Fig. 16)")
        ax = axs[1][j]
        ax.plot(_run_time(h), 1e3 * h["axial_strain"], color="C0", label="axial")
        ax.plot(_run_time(h), -1e3 * h["lateral_strain"], color="C1", label="lateral (expansion)")
        ax.set_ylabel("strain (10$^{-3}$)")
        ax.set_title(f"{t}: strains ({r.status}; seed Fig. 17)")
        ax.legend(fontsize=8)
        for a in axs[:, j]:
            a.set_xlabel("creep time (h)")
            a.grid(alpha=0.3)
    return _save(fig, out, "fig16_17_multistage_paths_and_strains.png"), \
        "Multistage creep: the stress paths (seed Fig. 16) and the axial and lateral strains they produce " \
        "(seed Fig. 17) against creep time."


def fig18_step_vs_unload(runs, out):
    step, lu = _multistage(runs)
    if not (step and lu):
        return None
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r, c, t in ((step, "C0", "step loading"), (lu, "C3", "loading–unloading")):
        h = r.history()
        _strains(ax, _run_time(h), h, c, f"{t}, axial", f"{t}, lateral")
    _style(ax, "creep time (h)", "strain (10$^{-3}$)", "Step loading against loading–unloading (seed Fig. 18)",
           legend=8)
    return _save(fig, out, "fig18_step_vs_load_unload.png"), \
        "Axial (solid) and lateral (dashed) strain of the two multistage paths (seed Fig. 18)."


def fig19_multistage_cracks(runs, out):
    step, lu = _multistage(runs)
    items = [(r, t) for r, t in ((step, "step loading"), (lu, "loading–unloading")) if r]
    if not items:
        return None
    fig, axs = plt.subplots(1, len(items), figsize=(6 * len(items), 4.2), squeeze=False)
    for ax, (r, t) in zip(axs[0], items):
        h = r.history()
        ax.plot(_run_time(h), h["cracks_tensile"], color=TENSILE, label="tensile")
        ax.plot(_run_time(h), h["cracks_shear"], color=SHEAR, label="shear")
        ax.plot(_run_time(h), h["cracks_tensile"] + h["cracks_shear"], color="k", label="total")
        ax2 = ax.twinx()
        ax2.plot(_run_time(h), h["axial_stress"] / MPA, color="0.6", lw=0.8)
        ax2.set_ylabel("axial stress (MPa, grey)")
        ax.set_xlabel("creep time (h)")
        ax.set_ylabel("microcracks")
        ax.set_title(f"{t} (seed Fig. 19)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    return _save(fig, out, "fig19_multistage_cracks.png"), \
        "Microcracks by mode through the multistage paths, with the axial stress in grey (seed Fig. 19)."


def fig20_multistage_maps(runs, out):
    step, lu = _multistage(runs)
    items = [(r, t) for r, t in ((step, "step loading"), (lu, "loading–unloading")) if r]
    if not items:
        return None
    return _crack_figure(items, out, "fig20_crack_maps_multistage.png",
                         "Microcracks after multistage creep (seed Fig. 20)"), \
        "Every microcrack of the multistage runs, red tensile, green shear (seed Fig. 20)."


# ---- triaxial creep -------------------------------------------------------------------------------------

def _tri_creep(runs):
    by = group_by([r for r in runs if r.kind == "triaxial_creep"], lambda r: round(r.confinement / MPA, 3))
    return {p: sorted({round(r.hold_stress / MPA, 3): r for r in sorted(v, key=lambda r: -r.seed)}.items())
            for p, v in by.items()}


def fig21_triaxial_creep(runs, out):
    tc = _tri_creep(runs)
    if not tc:
        return None
    fig, axs = plt.subplots(1, len(tc), figsize=(6 * len(tc), 4.5), squeeze=False)
    for ax, p in zip(axs[0], sorted(tc)):
        items = tc[p]
        for i, (s1, r) in enumerate(items):
            h = r.hold_positive()
            if h is None:
                continue
            _strains(ax, h["t"] / HOUR, h, plt.cm.viridis(i / max(1, len(items) - 1) * 0.9),
                     f"σ1 = {s1:g} MPa ({r.status})")
        _style(ax, "creep time (h, log scale)", "strain (10$^{-3}$; solid axial, dashed lateral)",
               f"σ3 = {p:g} MPa (seed Fig. 21)", log_x=True)
    return _save(fig, out, "fig21_triaxial_creep_curves.png"), \
        "Axial (solid) and lateral (dashed) creep curves under confinement (seed Fig. 21)."


def fig22_confinement_effect(runs, out):
    tc = _tri_creep(runs)
    common = sorted(set.intersection(*[set(s for s, _ in v) for v in tc.values()])) if len(tc) > 1 else []
    if not common:
        return None
    pick = [common[0], common[-1]] if len(common) > 1 else common
    fig, axs = plt.subplots(1, len(pick), figsize=(6 * len(pick), 4.5), squeeze=False)
    for ax, s1 in zip(axs[0], pick):
        for i, p in enumerate(sorted(tc)):
            r = dict(tc[p])[s1]
            h = r.hold_positive()
            if h is None:
                continue
            _strains(ax, h["t"] / HOUR, h, f"C{i}", f"σ3 = {p:g} MPa, axial", f"σ3 = {p:g} MPa, lateral")
        _style(ax, "creep time (h, log scale)", "strain (10$^{-3}$)", f"σ1 = {s1:g} MPa (seed Fig. 22)", log_x=True)
    return _save(fig, out, "fig22_confinement_effect.png"), \
        "The same axial stress under two confinements (seed Fig. 22)."


def fig23_24_triaxial_rates_cracks(runs, out):
    tc = _tri_creep(runs)
    if not tc:
        return None
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    for i, p in enumerate(sorted(tc)):
        s1 = [s for s, _ in tc[p]]
        rs = [r for _, r in tc[p]]
        axs[0].semilogy(s1, [r.value("secondary_axial_strain_rate_per_s", 0) or np.nan for r in rs], "o-",
                        color=f"C{i}", label=f"σ3 = {p:g} MPa, axial")
        axs[0].semilogy(s1, [r.value("secondary_lateral_strain_rate_per_s", 0) or np.nan for r in rs], "s--",
                        color=f"C{i}", label=f"σ3 = {p:g} MPa, lateral")
        axs[1].plot(s1, [r.value("cracks_total", 0) for r in rs], "o-", color=f"C{i}", label=f"σ3 = {p:g} MPa, total")
        axs[1].plot(s1, [r.value("cracks_tensile", 0) for r in rs], "^:", color=f"C{i}", label=f"σ3 = {p:g} MPa, tensile")
    axs[0].set_ylabel("secondary creep strain rate (1/s)")
    axs[0].set_title("Creep rate against axial stress (seed Fig. 23)")
    axs[1].set_ylabel("microcracks in the run")
    axs[1].set_title("Microcracks against axial stress (seed Fig. 24)")
    for ax in axs:
        ax.set_xlabel("axial stress σ1 (MPa)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    return _save(fig, out, "fig23_24_triaxial_rates_and_cracks.png"), \
        "Secondary creep rates (seed Fig. 23) and crack totals (seed Fig. 24) against axial stress at each " \
        "confinement."


def fig25_triaxial_maps(runs, out):
    tc = _tri_creep(runs)
    items = []
    for p in sorted(tc):
        failed = [(s, r) for s, r in tc[p] if r.failed]
        if failed:
            s, r = failed[-1]
            items.append((r, f"σ3 = {p:g} MPa, σ1 = {s:g} MPa"))
    if not items:
        return None
    return _crack_figure(items, out, "fig25_crack_maps_triaxial_creep.png",
                         "Microcracks after creep failure under confinement (seed Fig. 25)"), \
        "Every microcrack of the highest-stress failed triaxial creep run at each confinement (seed Fig. 25)."


ALL = ["fig04", "fig05a", "fig06", "fig07", "fig09", "fig10", "fig11", "fig12", "fig13", "fig14", "fig15",
       "fig16_17", "fig18", "fig19", "fig20", "fig21", "fig22", "fig23_24", "fig25"]


def draw_all(runs, out, lab, seed_rates, table1):
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    made = [
        fig04_psc_sensitivity(runs, out, table1),
        fig05a_stress_strain(runs, out, lab),
        fig06_triaxial(runs, out),
        fig07_envelope(runs, out, lab),
        fig09_creep_curves(runs, out),
        fig10_rate_histories(runs, out),
        fig11_rates_vs_stress(runs, out, seed_rates),
        fig12_volumetric(runs, out),
        fig13_cracks_normalised(runs, out),
        fig14_cracks_by_mode(runs, out),
        fig15_crack_maps(runs, out),
        fig16_17_multistage(runs, out),
        fig18_step_vs_unload(runs, out),
        fig19_multistage_cracks(runs, out),
        fig20_multistage_maps(runs, out),
        fig21_triaxial_creep(runs, out),
        fig22_confinement_effect(runs, out),
        fig23_24_triaxial_rates_cracks(runs, out),
        fig25_triaxial_maps(runs, out),
    ]
    return [(k, m) for k, m in zip(ALL, made) if m]
