"""The validation page's figures, drawn from a checked validation.json (see report/validation.py).

Each figure function returns (file name, caption) when it drew the figure, or (None, reason) when its data
are absent; the reason is one sentence for the page.

Markers: lab black circles, DEM blue squares, FEM orange diamonds; filled = the test was calibrated on, open =
predicted. Run-outs (no failure by the time shown) are triangles with an arrow towards longer times."""

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

MPA = 1e6
WIDTH, HEIGHT, DPI = 6.5, 4.4, 120
ENGINES = ("lab", "dem", "fem")
NAME = {"lab": "lab", "dem": "DEM", "fem": "FEM"}
COLOR = {"lab": "black", "dem": "#1f77b4", "fem": "#e66101"}
MARKER = {"lab": "o", "dem": "s", "fem": "D"}
SIZE = {"lab": 8.5, "dem": 7.0, "fem": 5.5}
LINE = {"lab": "--", "dem": "-", "fem": "-."}
# Sideways shift of the DEM and FEM markers, as a fraction of the axis span, so that coincident points show.
DODGE = {"lab": 0.0, "dem": -0.012, "fem": 0.012}
DODGE_NOTE = ("DEM and FEM markers are shifted slightly left and right of their true abscissa so that "
              "coincident points stay visible.")


def num(v):
    """v as a float when it is a finite number, else None."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return float(v) if math.isfinite(v) else None


def pos(v):
    """v as a float when it is a finite positive number (drawable on a log axis), else None."""
    v = num(v)
    return v if v is not None and v > 0 else None


def calibrated(role):
    """Whether a test's points are drawn filled: it was calibrated on (fem_fit: a DEM run the FEM was fitted to)."""
    return role in ("calibrate", "both", "fem_fit")


def _mark(ax, x, y, engine, filled, marker=None, size=None, zorder=3):
    c = COLOR[engine]
    ax.plot([x], [y], linestyle="none", marker=marker or MARKER[engine], ms=size or SIZE[engine],
            mec=c, mfc=c if filled else "white", mew=1.4, zorder=zorder)


def _runout(ax, x, y, engine, filled, up=True):
    """A run-out: a triangle at (x, y) and an arrow towards longer times (up on a log y axis, right on a log x)."""
    _mark(ax, x, y, engine, filled, marker="^" if up else ">", size=SIZE[engine] + 0.5, zorder=4)
    tip = (x, y * 2.2) if up else (x * 2.6, y)
    ax.annotate("", xy=tip, xytext=(x, y), zorder=4,
                arrowprops=dict(arrowstyle="-|>", color=COLOR[engine], lw=1.2, shrinkA=5, shrinkB=0,
                                mutation_scale=10))
    ax.plot([tip[0]], [tip[1]], alpha=0)  # takes the arrow's tip into the autoscaled limits


def _proxies(engines, runout=None, lateral=False):
    """Legend handles: one per engine drawn, the filled/open convention, and run-out and lateral markers."""
    h = [Line2D([], [], ls="none", marker=MARKER[e], ms=SIZE[e] - 1, color=COLOR[e], label=NAME[e])
         for e in ENGINES if e in engines]
    if lateral:
        h.append(Line2D([], [], ls=":", marker="v", ms=6, color="0.35", label="lateral rate (same colours)"))
    h.append(Line2D([], [], ls="none", marker="o", ms=6.5, color="0.45", label="filled: calibrated on"))
    h.append(Line2D([], [], ls="none", marker="o", ms=6.5, mec="0.45", mfc="white", mew=1.4, label="open: predicted"))
    if runout:
        h.append(Line2D([], [], ls="none", marker=runout, ms=7, color="0.45", label="run-out: no failure by then"))
    return h


def _widen_log(get, set_, decades=1.5):
    """Widens a log axis to span at least `decades` decades about its geometric centre."""
    lo, hi = get()
    if lo > 0 and hi > 0 and math.log10(hi / lo) < decades:
        c = math.sqrt(lo * hi)
        f = 10 ** (decades / 2)
        set_(c / f, c * f)


def _finish(ax, xlabel, ylabel, title, handles, logx=False, logy=False, loc="best"):
    if logx:
        ax.set_xscale("log")
        _widen_log(ax.get_xlim, ax.set_xlim)
    if logy:
        ax.set_yscale("log")
        _widen_log(ax.get_ylim, ax.set_ylim)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=11)
    ax.grid(alpha=0.3, which="major")
    if logx or logy:
        ax.grid(alpha=0.08, which="minor")
    ax.legend(handles=handles, fontsize=8, loc=loc, framealpha=0.9)


def _save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, "figures", name), dpi=DPI)
    plt.close(fig)
    return name


def _span(values, floor):
    values = [v for v in values if v is not None]
    if not values:
        return floor
    return max(max(values) - min(values), floor)


def _roles_sentence(items):
    """'Calibrated on: a, b. Predicted: c.' from (test, role) pairs."""
    cal = [str(t) for t, r in items if calibrated(r) and r != "fem_fit"]
    fit = [str(t) for t, r in items if r == "fem_fit"]
    pre = [str(t) for t, r in items if not calibrated(r)]
    out = []
    if cal:
        out.append("Calibrated on (filled): " + ", ".join(cal) + ".")
    if fit:
        out.append("DEM runs without a lab test that the FEM was fitted to (filled): " + ", ".join(fit) + ".")
    if pre:
        out.append("Predicted (open): " + ", ".join(pre) + ".")
    return " ".join(out)


def _friction_angle(env):
    phi = num(env.get("friction_angle_deg"))
    q = num(env.get("slope"))
    if phi is None and q is not None and q > 0:
        phi = math.degrees(math.asin((q - 1) / (q + 1)))
    return phi


# ---- (a) strength envelope -------------------------------------------------------------------------------

def strength_envelope(data, out):
    rows = [r for r in data.get("strength") or [] if num(r.get("sigma3")) is not None]
    pts = {e: [(num(r["sigma3"]) / MPA, num(r.get(e + "_peak")) / MPA, r.get("role"), r.get("test"))
               for r in rows if num(r.get(e + "_peak")) is not None] for e in ENGINES}
    envs = {e: v for e, v in (data.get("envelopes") or {}).items()
            if e in ENGINES and isinstance(v, dict) and num(v.get("ucs")) is not None
            and num(v.get("slope")) is not None}
    if not any(pts.values()):
        return None, "No strength test has a peak stress for any engine."
    fig, ax = plt.subplots(figsize=(WIDTH, HEIGHT))
    x_all = [p[0] for e in ENGINES for p in pts[e]]
    xmax = max(x_all + [0.0])
    dx = _span(x_all + [0.0], 1.0)
    for e in ENGINES:
        for s3, s1, role, _ in pts[e]:
            _mark(ax, s3 + DODGE[e] * dx, s1, e, calibrated(role))
    handles = _proxies([e for e in ENGINES if pts[e]])
    x = [0.0, max(1.0, 1.12 * xmax)]
    for e in ENGINES:
        if e not in envs:
            continue
        env = envs[e]
        c0, q = num(env["ucs"]) / MPA, num(env["slope"])
        phi = _friction_angle(env)
        line, = ax.plot(x, [c0 + q * v for v in x], LINE[e], color=COLOR[e], lw=1.3, zorder=2)
        label = f"{NAME[e]} Mohr–Coulomb" + (f", φ = {phi:.1f}°" if phi is not None else "")
        handles.append(Line2D([], [], ls=LINE[e], color=COLOR[e], lw=1.3, label=label))
    ax.set_xlim(left=-0.04 * x[1], right=x[1])
    ytop = max([p[1] for e in ENGINES for p in pts[e]]
               + [num(envs[e]["ucs"]) / MPA + num(envs[e]["slope"]) * x[1] for e in envs])
    ax.set_ylim(0, 1.08 * ytop)
    _finish(ax, "confining stress σ3 (MPa)", "peak axial stress σ1 (MPa)",
            "Strength envelope: peak σ1 against σ3", handles, loc="upper left")
    name = _save(fig, out, "strength_envelope.png")
    lines = [f"{NAME[e]} (φ = {_friction_angle(envs[e]):.1f}° from {envs[e].get('points', '?')} points)"
             if _friction_angle(envs[e]) is not None else NAME[e] for e in ENGINES if e in envs]
    missing = [NAME[e] for e in ("dem", "fem") if not pts[e]]
    cap = ("Peak axial stress σ1 against confining stress σ3 for each strength test: lab (black circles), DEM "
           "(blue squares), FEM (orange diamonds). " + _roles_sentence([(r.get("test"), r.get("role")) for r in rows])
           + (" Lines: the Mohr–Coulomb fit σ1 = UCS + q σ3 through each engine's points — "
              + ", ".join(lines) + "."
              if lines else " No engine has a Mohr–Coulomb fit (fewer than two points).")
           + (" No " + " or ".join(missing) + " peaks." if missing else "") + " " + DODGE_NOTE)
    return name, cap


# ---- (b) creep rate against stress -----------------------------------------------------------------------

def _engine(row, e):
    v = row.get(e)
    return v if isinstance(v, dict) else {}


def _sigma1(row, e):
    """The axial stress of an engine's creep result in MPa: the engine's own sigma1 when it gives one, else the
    test's; None when neither is a positive number."""
    v = pos(_engine(row, e).get("sigma1")) if e != "lab" else None
    v = v if v is not None else pos(row.get("sigma1"))
    return v / MPA if v is not None else None


def _rate_key(row, e, key):
    """The engine's rate of the kind the lab gives: its secondary rate where the data are secondary rates."""
    if e != "lab" and row.get("rates") == "secondary":
        return key.replace("min_", "secondary_")
    return key


def _series(rows, e, key):
    """[(sigma1 in MPa, value, role)] sorted by sigma1, for the rows where both are drawable."""
    pts = [(_sigma1(r, e), pos(_engine(r, e).get(_rate_key(r, e, key))), r.get("role")) for r in rows]
    return sorted((p for p in pts if p[0] is not None and p[1] is not None), key=lambda p: p[0])


def creep_rates(data, out):
    rows = data.get("creep") or []
    axial = {e: _series(rows, e, "min_axial_rate") for e in ENGINES}
    lateral = {e: _series(rows, e, "min_lateral_rate") for e in ENGINES}
    if not any(axial.values()):
        return None, "No creep test has a minimum axial strain rate for any engine."
    fig, ax = plt.subplots(figsize=(WIDTH, HEIGHT))
    dx = _span([p[0] for e in ENGINES for p in axial[e]], 1.0)
    for e in ENGINES:
        for series, marker, ls in ((axial[e], MARKER[e], "-"), (lateral[e], "v", ":")):
            if not series:
                continue
            xs = [p[0] + DODGE[e] * dx for p in series]
            if e != "lab" and len(series) > 1:
                ax.plot(xs, [p[1] for p in series], ls, color=COLOR[e], lw=0.9, alpha=0.7, zorder=2)
            for xv, (_, y, role) in zip(xs, series):
                _mark(ax, xv, y, e, calibrated(role), marker=marker,
                      size=SIZE[e] if marker == MARKER[e] else SIZE[e] - 0.5)
    handles = _proxies([e for e in ENGINES if axial[e]], lateral=any(lateral.values()))
    secondary = any(r.get("rates") == "secondary" for r in rows)
    _finish(ax, "axial stress σ1 (MPa)",
            "secondary creep strain rate (1/s)" if secondary else "minimum creep strain rate (1/s)",
            ("Secondary" if secondary else "Minimum") + " creep strain rate against axial stress", handles,
            logy=True, loc="upper left")
    name = _save(fig, out, "creep_rate_vs_stress.png")
    s3 = sorted({num(r.get("sigma3")) / MPA for r in rows if num(r.get("sigma3")) is not None})
    kind = "Secondary" if secondary else "Minimum"
    cap = (kind + " axial creep strain rate against axial stress σ1 for each creep test, lab, DEM and FEM (each "
           "run at the stress it held"
           + ("; the engines' secondary rates, over the middle third of each hold, where the data are secondary "
              "rates)" if secondary else ")")
           + ("; the " + kind.lower() + " lateral rates are drawn as downward triangles with dotted lines in the same colours"
              if any(lateral.values()) else "") + ". "
           + (f"Confining stress σ3 = {', '.join(f'{v:g}' for v in s3)} MPa. " if s3 else "")
           + _roles_sentence([(r.get("test"), r.get("role")) for r in rows]) + " " + DODGE_NOTE)
    return name, cap


# ---- (c) time to failure against stress ------------------------------------------------------------------

def _engine_time(d):
    """(time, run_out) for a DEM or FEM creep result: its time to failure, or its duration when it did not fail."""
    if d.get("failed") is False:
        t = pos(d.get("duration"))
        return (t, True) if t is not None else (None, None)
    t = pos(d.get("time_to_failure"))
    return (t, False) if t is not None else (None, None)


def _lab_time(d):
    t = pos(d.get("time_to_failure"))
    if t is not None:
        return t, False
    t = pos(d.get("no_failure_by"))
    return (t, True) if t is not None else (None, None)


def time_to_failure(data, out):
    rows = data.get("creep") or []
    pts = {e: [] for e in ENGINES}
    for r in rows:
        for e in ENGINES:
            t, run_out = (_lab_time if e == "lab" else _engine_time)(_engine(r, e))
            if t is not None and _sigma1(r, e) is not None:
                pts[e].append((_sigma1(r, e), t, run_out, r.get("role")))
    if not any(pts.values()):
        return None, "No creep test has a time to failure, a run-out time or a run duration for any engine."
    fig, ax = plt.subplots(figsize=(WIDTH, HEIGHT))
    dx = _span([p[0] for e in ENGINES for p in pts[e]], 1.0)
    for e in ENGINES:
        for s1, t, run_out, role in pts[e]:
            xv = s1 + DODGE[e] * dx
            if run_out:
                _runout(ax, xv, t, e, calibrated(role), up=True)
            else:
                _mark(ax, xv, t, e, calibrated(role))
    runouts = any(p[2] for e in ENGINES for p in pts[e])
    handles = _proxies([e for e in ENGINES if pts[e]], runout="^" if runouts else None)
    _finish(ax, "axial stress σ1 (MPa)", "time to failure (s)", "Time to creep failure against axial stress",
            handles, logy=True, loc="upper right")
    name = _save(fig, out, "time_to_failure_vs_stress.png")
    cap = ("Time to creep failure against axial stress σ1: lab failed tests, DEM and FEM t_f. Upward triangles "
           "with arrows are run-outs: the lab's no-failure-by time, and for DEM and FEM the run's duration when it "
           "did not fail. " + _roles_sentence([(r.get("test"), r.get("role")) for r in rows]) + " " + DODGE_NOTE)
    return name, cap


# ---- (d) static fatigue ----------------------------------------------------------------------------------

def static_fatigue(data, out):
    roles = {d.get("name"): d.get("role") for d in data.get("datasets") or [] if isinstance(d, dict)}
    pts = {e: [] for e in ENGINES}
    lab_names = []
    for r in data.get("static_fatigue") or []:
        ratio, t = num(r.get("stress_ratio")), pos(r.get("time_to_failure"))
        if ratio is None or t is None:
            continue
        role = roles.get(r.get("dataset"), "predict")
        pts["lab"].append((t, ratio, r.get("failed") is False, role))
        lab_names.append((r.get("test") or r.get("dataset") or "?", role))
    creep_lab = []
    for r in data.get("creep") or []:
        ratio = num(r.get("stress_ratio"))
        if ratio is None:
            continue
        for e in ENGINES:
            t, run_out = (_lab_time if e == "lab" else _engine_time)(_engine(r, e))
            if t is not None:
                pts[e].append((t, ratio, run_out, r.get("role")))
                if e == "lab":
                    creep_lab.append(r.get("test"))
    if not any(pts.values()):
        return None, ("No static-fatigue point: no lab static-fatigue test, and no creep test with a stress ratio "
                      "and a time to failure or run-out.")
    fig, ax = plt.subplots(figsize=(WIDTH, HEIGHT))
    dy = _span([p[1] for e in ENGINES for p in pts[e]], 0.1) * 3.0
    for e in ENGINES:
        for t, ratio, run_out, role in pts[e]:
            yv = ratio + DODGE[e] * dy
            if run_out:
                _runout(ax, t, yv, e, calibrated(role), up=False)
            else:
                _mark(ax, t, yv, e, calibrated(role))
    runouts = any(p[2] for e in ENGINES for p in pts[e])
    handles = _proxies([e for e in ENGINES if pts[e]], runout=">" if runouts else None)
    _finish(ax, "time to failure (s)", "stress ratio σ1 / strength (–)", "Static fatigue: stress ratio against "
            "time to failure", handles, logx=True, loc="upper right")
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo - 0.02, hi + 0.02)
    name = _save(fig, out, "static_fatigue.png")
    parts = []
    if lab_names:
        parts.append("the lab static-fatigue tests (" + ", ".join(n for n, _ in lab_names) + ")")
    if creep_lab:
        parts.append("the lab creep tests (" + ", ".join(creep_lab) + ") at their stress ratio")
    tests = lab_names + [(r.get("test"), r.get("role")) for r in data.get("creep") or []
                         if num(r.get("stress_ratio")) is not None]
    cap = ("Stress ratio against time to failure: " + (" and ".join(parts) + "; " if parts else "")
           + "DEM and FEM creep runs at each creep test's stress ratio (their t_f, or the run's duration when they "
           "did not fail). Rightward triangles with arrows are run-outs. " + _roles_sentence(tests)
           + (" A static-fatigue test counts as calibrated on or predicted by its dataset's role." if lab_names else "")
           + " DEM and FEM markers are shifted slightly down and up of their true stress ratio so that coincident "
             "points stay visible.")
    return name, cap


FIGURES = (("envelope", "Strength envelope", strength_envelope),
           ("creep_rate", "Creep rate against stress", creep_rates),
           ("time_to_failure", "Time to failure against stress", time_to_failure),
           ("static_fatigue", "Static fatigue", static_fatigue))


def draw_all(data, out):
    """[(key, title, file name or None, caption or the reason it was not drawn)] for the four figures."""
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    made = []
    for key, title, fn in FIGURES:
        name, text = fn(data, out)
        made.append((key, title, name, text))
    return made
