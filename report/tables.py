"""The report's tables: headline numbers beside the seed's, ensembles over packing seeds, and each finding
of the seed checked with a number."""

import numpy as np

from figures import creep_rate_rows, fit_mohr_coulomb, peaks
from runs import group_by, stats

MPA = 1e6


def _fmt(v, digits=3):
    if v is None:
        return "—"
    if isinstance(v, str):
        return v
    if v == 0:
        return "0"
    a = abs(v)
    if 1e-2 <= a < 1e4:
        return f"{v:.{digits}g}" if a < 10 ** digits else f"{v:.0f}"
    return f"{v:.{digits}g}".replace("e-0", "e-").replace("e+0", "e").replace("e+", "e")


def ucs_runs(runs):
    """The unconfined strength tests, each specimen once: a study's triaxial σ3 = 0 case is its UCS case
    again (same seed, the same peak to the last bit) and would count that seed twice."""
    out, seen = [], set()
    for r in sorted((r for r in runs if r.kind == "strength" and r.confinement == 0 and r.value("ucs_pa", 0) > 0),
                    key=lambda r: r.name):
        key = (r.seed, r.value("ucs_pa", 0), r.value("youngs_modulus_pa", 0))
        if key not in seen:
            seen.add(key)
            out.append(r)
    return out


def ensembles(runs):
    """Rows: quantity, n seeds, mean, sd, min, max (UCS, E, nu; t_f and secondary rate per creep level)."""
    rows = []
    u = ucs_runs(runs)
    for key, name, unit, f in (("ucs_pa", "UCS", "MPa", 1 / MPA), ("youngs_modulus_pa", "E", "GPa", 1e-9),
                               ("poisson_ratio", "ν", "–", 1.0)):
        s = stats([r.value(key, 0) * f for r in u if r.value(key, 0)])
        if s:
            rows.append((f"{name} ({unit})", s, [r.seed for r in u]))
    for row in creep_rate_rows(runs):
        pct = f"{100 * row['level']:.0f}% UCS"
        s = stats(row["tf"])
        if s and row["n"] > 0:
            rows.append((f"t_f at {pct} (s)", s, [r.seed for r in row["runs"] if r.time_to_failure]))
        s = stats([r.value("secondary_axial_strain_rate_per_s", 0) for r in row["runs"]
                   if r.value("secondary_axial_strain_rate_per_s", 0)])
        if s and row["n"] > 1:
            rows.append((f"secondary axial rate at {pct} (1/s)", s, [r.seed for r in row["runs"]]))
    return rows


def headline(runs, lab, seed_rates):
    """Rows: quantity, rockcreep (mean over seeds), seed / lab value, source."""
    rows = []
    u = ucs_runs(runs)
    for key, name, f, labkey, unit in (("ucs_pa", "UCS", 1 / MPA, "ucs", "MPa"),
                                       ("youngs_modulus_pa", "Young's modulus E", 1e-9, "youngs_modulus", "GPa"),
                                       ("poisson_ratio", "Poisson's ratio ν", 1.0, "poisson_ratio", "–")):
        s = stats([r.value(key, 0) * f for r in u if r.value(key, 0)])
        ref = lab.get(labkey)
        rows.append((f"{name} ({unit})", _fmt(s["mean"]) + (f" ± {_fmt(s['sd'], 2)} (n={s['n']})" if s else "")
                     if s else "—", _fmt(ref * f if ref else None), "lab, dry 50 × 100 mm (seed §3.2)"))
    pk = peaks(runs)
    fit = fit_mohr_coulomb([p[0] / MPA for p in pk], [p[1] / MPA for p in pk]) if len(pk) > 1 else None
    rows.append(("friction angle from the triaxial peaks (°)", _fmt(fit[2]) if fit else "—", "30–45 (sandstones)",
                 "Mohr–Coulomb fit to the peaks"))
    rows.append(("cohesion from the triaxial peaks (MPa)", _fmt(fit[3]) if fit else "—", "—", "Mohr–Coulomb fit"))
    for row in creep_rate_rows(runs):
        lvl = row["level"]
        pct = f"{100 * lvl:.0f}% UCS"
        ref = seed_rates.get(round(lvl, 2)) if seed_rates else None
        rows.append((f"secondary axial creep rate at {pct} (1/s)", _fmt(row["axial"]),
                     _fmt(ref[0] if ref else None), "seed DEM (§4.1.1)"))
        rows.append((f"secondary lateral creep rate at {pct} (1/s)", _fmt(row["lateral"]),
                     _fmt(ref[1] if ref else None), "seed DEM (§4.1.1)"))
        ratio = row["lateral"] / row["axial"] if row["axial"] and row["lateral"] else None
        rows.append((f"lateral / axial rate at {pct}", _fmt(ratio), _fmt(ref[1] / ref[0]) if ref else "—",
                     "seed DEM"))
        tf = stats(row["tf"])
        outcome = f"{_fmt(tf['mean'])} ({row['failed']}/{row['n']} failed)" if tf else f"no failure (0/{row['n']})"
        seed_tf = "no failure" if lvl < 0.65 else "fails"
        rows.append((f"time to failure at {pct} (s)", outcome, seed_tf, "seed DEM (§4.1.1, Fig. 9)"))
        rs = [r for r in row["runs"] if r.failed]
        if rs:
            ten = np.mean([r.value("cracks_tensile", 0) for r in rs])
            tot = np.mean([r.value("cracks_total", 0) for r in rs])
            rows.append((f"cracks at the end of the {pct} run: total, tensile share", f"{tot:.0f}, "
                         f"{ten / tot:.2f}" if tot else "—", "tensile dominate", "seed DEM (§4.1.2)"))
    return rows


def _verdict(ok):
    return "agrees" if ok else "differs"


def findings(runs):
    """Rows: finding, seed's statement, measured value, agrees/differs, why (where it differs)."""
    out = []
    rows = creep_rate_rows(runs)
    # 1. No failure at 50 and 60% of UCS.
    low = [row for row in rows if row["level"] < 0.65]
    if low:
        failed = {f"{100 * r['level']:.0f}%": (r["failed"], r["n"], stats(r["tf"])) for r in low}
        text = "; ".join(f"{k}: {f}/{n} failed" + (f", t_f {_fmt(s['mean'])} s" if s else "")
                         for k, (f, n, s) in failed.items())
        ok = all(f == 0 for f, _, _ in failed.values())
        out.append(("no failure at 50 and 60% of UCS", "strain rate decays to ~0 (Fig. 9)", text, _verdict(ok),
                    "" if ok else "the bonds above the activation stress keep corroding until the specimen "
                    "fails; a higher σa or a lower bond stress at these levels stops them"))
    # 2. Rate up about tenfold per 10% of UCS, linear on a semi-log plot.
    hi = [row for row in rows if row["axial"] and row["failed"] > 0]
    if len(hi) >= 2:
        lv = np.array([r["level"] for r in hi])
        lr = np.log10([r["axial"] for r in hi])
        slope, icpt = np.polyfit(lv, lr, 1)
        per10 = 10 ** (0.1 * slope)
        pred = slope * lv + icpt
        r2 = 1 - np.sum((lr - pred) ** 2) / max(np.sum((lr - lr.mean()) ** 2), 1e-300)
        ok = 3 <= per10 <= 30 and (len(hi) < 3 or r2 > 0.9)
        out.append(("axial rate up about tenfold per 10% of UCS, linear on a semi-log plot",
                    "×5.7 (70→80%), ×3.3 (80→90%): 'about an order of magnitude' (Fig. 11)",
                    f"×{per10:.3g} per 10% UCS over {', '.join(f'{100 * l:.0f}' for l in lv)}%; "
                    f"semi-log R² {r2:.3f}", _verdict(ok),
                    "" if ok else "the rate's stress sensitivity (β2, σa) differs from the seed's"))
    # 3. Tensile cracks dominate.
    failed = [r for r in runs if r.kind == "creep" and r.failed]
    if failed:
        t_hold = sum(r.value("creep_cracks_tensile_before_collapse", 0) for r in failed)
        s_hold = sum(r.value("creep_cracks_shear_before_collapse", 0) for r in failed)
        t_all = sum(r.value("cracks_tensile", 0) for r in failed)
        a_all = sum(r.value("cracks_total", 0) for r in failed)
        share_hold = t_hold / (t_hold + s_hold) if t_hold + s_hold else None
        share_all = t_all / a_all if a_all else None
        ok = share_all is not None and share_all > 0.5
        out.append(("tensile cracks dominate creep failure", "tensile dominate, shear secondary (§4.1.2, §5)",
                    f"tensile share {_fmt(share_all, 2)} of all cracks at the end, {_fmt(share_hold, 2)} of "
                    f"the creep cracks before the collapse ({len(failed)} failed runs)", _verdict(ok),
                    "" if ok else "shear-critical bonds: see the calibration's tensile-share target"))
        # 4. Three-stage crack growth.
        acc = []
        for r in failed:
            g = r.summary.get("crack_growth") or []
            if len(g) < 5:
                continue
            f = {round(p["t_over_tf"], 2): p["tensile"] + p["shear"] for p in g}
            if not all(k in f for k in (0.05, 0.3, 0.7, 0.85, 0.95)):
                continue
            mid = (f[0.7] - f[0.3]) / 0.4
            end = (f[0.95] - f[0.85]) / 0.1
            start = f[0.05] / 0.05
            acc.append((r.level, start / mid if mid else None, end / mid if mid else None))
        if acc:
            slow = [s is not None and s < 1 for _, s, _ in acc]
            rapid = [e is not None and e > 1.5 for _, _, e in acc]
            ok = all(slow) and all(rapid)
            why = []
            if not all(slow):
                starts = [s for _, s, _ in acc if s is not None]
                why.append(f"cracking starts fast, not slow: the first 5% of t_f cracks {_fmt(np.median(starts), 2)}× "
                           f"as fast as the middle (median; faster in {len(acc) - sum(slow)} of {len(acc)} runs)")
            if not all(rapid):
                why.append(f"it speeds up before t_f (last 10% over the middle > 1.5) in {sum(rapid)} of {len(acc)} "
                           "runs only")
            out.append(("three-stage crack growth: slow start, linear, then rapid",
                        "negligible, linear, sharp rise (Fig. 13)",
                        "; ".join(f"{100 * l:.0f}%: start/middle rate {_fmt(s, 2)}, end/middle {_fmt(e, 2)}"
                                  for l, s, e in acc), _verdict(ok), "; ".join(why)))
        # 5. Compaction then dilatancy.
        vv = []
        for r in failed:
            h = r.hold()
            if h is None:
                continue
            v = h["volumetric_strain"] - h["volumetric_strain"][0]
            tf = r.time_to_failure or h["t"][-1]
            k = h["t"] < tf
            if k.sum() < 3:
                continue
            # Volumetric strain from the start of the test (+ compaction): the ramp compacts the specimen,
            # the hold turns it dilatant by t_f.
            vv.append((r.level, h["volumetric_strain"][0], h["volumetric_strain"][k][-1]))
        if vv:
            good = [s > 0 and e < 0 for _, s, e in vv]
            # One sample of a random material may miss: the finding holds when nine in ten runs show it.
            ok = sum(good) >= 0.9 * len(good)
            odd = [(l, s, e) for (l, s, e), g in zip(vv, good) if not g]
            out.append(("compaction, then dilatancy", "volume shrinks, then grows sharply before failure (Fig. 12)",
                        f"{sum(good)} of {len(good)} runs compacted when the hold starts and dilatant at t_f; " +
                        "; ".join(f"{100 * l:.0f}%: {1e6 * s:+.0f} µε at the hold's start, {1e6 * e:+.0f} µε at t_f"
                                  for l, s, e in vv), _verdict(ok),
                        "; ".join(f"{100 * l:.0f}%: {'dilatant when the hold starts' if s <= 0 else 'not dilatant by t_f'}"
                                  f" ({1e6 * e:+.0f} µε)" for l, s, e in odd)))
    # 6. Lateral rate above axial.
    both = [row for row in rows if row["axial"] and row["lateral"] and row["failed"]]
    if both:
        ratios = [(row["level"], row["lateral"] / row["axial"]) for row in both]
        ok = all(q > 1 for _, q in ratios)
        out.append(("lateral creep rate above axial", "lateral/axial 2.6, 3.4, 6.5 at 70/80/90% (Fig. 11)",
                    ", ".join(f"{100 * l:.0f}%: {q:.2f}" for l, q in ratios), _verdict(ok),
                    "" if ok else "the specimen dilates more slowly than it shortens at these levels"))
    # 7. Confinement lowers the rate and lengthens t_f.
    tc = group_by([r for r in runs if r.kind == "triaxial_creep"], lambda r: round(r.hold_stress / MPA, 1))
    pairs = []
    for s1, rs in sorted(tc.items()):
        by = {round(r.confinement / MPA, 1): r for r in rs}
        if len(by) >= 2:
            lo, hi_ = min(by), max(by)
            pairs.append((s1, lo, hi_, by[lo], by[hi_]))
    if pairs:
        txt, ok = [], True
        for s1, lo, hi_, a, b in pairs:
            ra = a.value("secondary_axial_strain_rate_per_s", 0)
            rb = b.value("secondary_axial_strain_rate_per_s", 0)
            ta, tb = a.time_to_failure, b.time_to_failure
            slower = (rb <= ra) if (ra and rb) else True
            longer = (tb is None) or (ta is not None and tb >= ta)
            ok = ok and slower and longer
            txt.append(f"σ1 {s1:g} MPa: rate {_fmt(ra)} → {_fmt(rb)} 1/s, t_f {_fmt(ta)} → "
                       f"{_fmt(tb) if tb else 'no failure'} s (σ3 {lo:g} → {hi_:g} MPa)")
        out.append(("confinement lowers the creep rate and lengthens t_f", "rate at σ3 = 10 MPa below 5 MPa (Fig. 23)",
                    "; ".join(txt), _verdict(ok), ""))
    # 8. Step loading vs loading-unloading.
    step = [r for r in runs if r.kind == "multistage_step"]
    lu = [r for r in runs if r.kind == "load_unload"]
    if step and lu:
        def loaded_time(r):
            """Creep time spent in holds above the unloading level, up to failure or the end."""
            h = r.history()
            hold_idx = [i for i, (k, _) in enumerate(r.stages) if k == "hold"]
            total = 0.0
            low = min(r.hold_stresses) if r.hold_stresses else 0
            for i in hold_idx:
                m = h["stage"] == i
                if m.sum() < 2:
                    continue
                if np.median(h["axial_stress"][m]) <= low * 1.02 and any(k == "unload" for k, _ in r.stages[:i]):
                    continue
                total += h["creep_time"][m][-1] - h["creep_time"][m][0]
            return total
        a, b = step[0], lu[0]
        ta, tb = loaded_time(a), loaded_time(b)
        ok = (b.failed and (not a.failed or tb < ta))
        out.append(("loading–unloading fails sooner than step loading", "unloading to 50% still harms: shorter t_f "
                    "under load (Fig. 18)", f"time under the loading stages: step {ta / 3600:.2f} h ({a.status}), "
                    f"loading–unloading {tb / 3600:.2f} h ({b.status})", _verdict(ok), ""))
    # 9. Cracks keep forming during unloading.
    if lu:
        r = lu[0]
        h = r.history()
        formed = 0
        for i, (k, _) in enumerate(r.stages):
            if k == "unload" or (k == "hold" and i > 0 and r.stages[i - 1][0] == "unload"):
                m = h["stage"] == i
                if m.sum() >= 2:
                    c = h["cracks_tensile"][m] + h["cracks_shear"][m]
                    formed += int(c[-1] - c[0])
        out.append(("cracks keep forming during unloading", "microcracks form in the 50% holds after unloading "
                    "(Fig. 19b)", f"{formed} cracks formed in the unloading stages and the holds at the unloaded "
                    "level", _verdict(formed > 0), "" if formed > 0 else "no bond stays above σa at 50%"))
    # 10. Crack totals fall with axial stress under confinement.
    by_p = group_by([r for r in runs if r.kind == "triaxial_creep" and r.failed], lambda r: round(r.confinement / MPA, 1))
    slopes, single = [], []
    for p, rs in sorted(by_p.items()):
        if len({r.hold_stress for r in rs}) >= 2:
            x = [r.hold_stress / MPA for r in rs]
            y = [r.value("cracks_total", 0) for r in rs]
            s = np.polyfit(x, y, 1)[0]
            slopes.append((p, s, 100 * s / np.mean(y), min(y), max(y), len(rs)))
        else:
            single.append(p)
    if slopes:
        ok = all(s < 0 for _, s, *_ in slopes)
        measured = "; ".join(f"σ3 {p:g} MPa ({n} failed levels): {s:+.1f} cracks per MPa ({rel:+.2f}% of the mean per MPa)"
                             for p, s, rel, lo, hi, n in slopes)
        why = ""
        if not ok:
            why = "; ".join(f"at σ3 {p:g} MPa the failed runs end with {lo:.0f}–{hi:.0f} cracks, "
                            + ("flat within ±{:.0f}%".format(50 * (hi - lo) / ((hi + lo) / 2)) if abs(rel) < 1
                               else "rising with σ1") for p, s, rel, lo, hi, n in slopes if s >= 0)
            if single:
                why += "; " + ", ".join(f"{p:g}" for p in single) + " MPa: one failed level only (the lower σ1 arrest)"
            why += "; in the seed every level fails (Fig. 21)"
        out.append(("crack totals fall with axial stress under confinement", "total cracks decrease linearly with "
                    "σ1 at σ3 = 5 and 10 MPa (Fig. 24a)", measured, _verdict(ok), why))
    return out
