"""rockcreep validation report: one page from the validation.json that `rockcreep validate` writes.

    /usr/bin/python3 report/validation.py DIR --out REPORT_DIR [--version V]

Reads DIR/validation.json (format: notes/validation_json.md) and writes REPORT_DIR/index.html,
REPORT_DIR/figures/*.png and REPORT_DIR/checks.csv (the checks table as data). It writes REPORT_DIR.part and
renames it into place at the end, so an existing REPORT_DIR is replaced only by a complete report. Bad input
(no file, malformed JSON, a missing required key, a value of the wrong type) gives one `error:` line on
stderr, exit status 2, and writes nothing.
"""

import argparse
import csv
import datetime
import html
import json
import math
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import validation_figures as vfig  # noqa: E402

PROG = "rockcreep: validation report"
MPA = 1e6
ENGINES = ("lab", "dem", "fem")
STATUSES = ("pass", "fail", "not reached", "not run", "info")
CSV_COLUMNS = ("group", "quantity", "test", "unit", "lab", "dem", "fem", "dem_error", "fem_error", "tolerance",
               "dem_pass", "fem_pass", "status", "note")

# The keys each part must have ("required") and the keys it may have ("optional"), with their types:
# num, str, bool, list, dict, or text (a string or a number); a trailing "!" means null is not allowed.
SCHEMA = {
    "top": ({"suite": "str", "title": "str", "tool": "str", "date": "str", "specimen": "str", "seeds": "list",
             "datasets": "list", "strength": "list", "envelopes": "dict", "creep": "list", "static_fatigue": "list",
             "laws": "list", "checks": "list!", "summary": "dict!"},
            {"suite_file": "str", "quick": "bool", "fem_built": "bool", "fem_note": "str", "material": "str",
             "fem_material": "str"}),
    "datasets": ({"name": "str", "kind": "str", "source": "str", "role": "str"}, {"file": "str", "tests": "num"}),
    "strength": ({"test": "text", "role": "str", "sigma3": "num", "lab_peak": "num", "dem_peak": "num",
                  "fem_peak": "num"},
                 {"dataset": "str", "lab_youngs_modulus": "num", "dem_youngs_modulus": "num",
                  "fem_youngs_modulus": "num"}),
    "envelope": ({"friction_angle_deg": "num", "ucs": "num", "slope": "num"},
                 {"cohesion": "num", "points": "num", "r_squared": "num"}),
    "creep": ({"test": "text", "role": "str", "sigma1": "num", "stress_ratio": "num", "lab": "dict", "dem": "dict",
               "fem": "dict"}, {"dataset": "str", "sigma3": "num"}),
    "creep_lab": ({"min_axial_rate": "num", "time_to_failure": "num", "no_failure_by": "num"},
                  {"min_lateral_rate": "num"}),
    "creep_engine": ({"min_axial_rate": "num", "time_to_failure": "num", "failed": "bool", "duration": "num"},
                     {"min_lateral_rate": "num", "secondary_axial_rate": "num", "time_of_minimum": "num",
                      "sigma1": "num"}),
    "static_fatigue": ({"stress_ratio": "num", "time_to_failure": "num", "failed": "bool"},
                       {"dataset": "str", "test": "text", "sigma3": "num"}),
    "laws": ({"engine": "str!", "monkman_grant": "dict", "minimum_time": "dict", "semi_log": "dict"},
             {"tests": "num"}),
    "monkman_grant": ({"constant": "num", "log10_spread": "num", "exponent": "num"}, {"tests": "num"}),
    "minimum_time": ({"mean_ratio": "num", "min_ratio": "num", "max_ratio": "num", "log_slope": "num"},
                     {"tests": "num"}),
    "semi_log": ({"slope_per_mpa": "num", "r_squared": "num"}, {"tests": "num"}),
    "checks": ({"group": "str", "quantity": "str!", "test": "text", "unit": "str", "lab": "num", "dem": "num",
                "fem": "num", "status": "str!"},
               {"dem_error": "text", "fem_error": "text", "tolerance": "text", "dem_pass": "bool", "fem_pass": "bool",
                "note": "str"}),
    "summary": ({"checks": "num!", "passed": "num!", "failed": "num!", "not_reached": "num!", "not_run": "num!"}, {}),
}
TYPE_WORDS = {"num": "a number", "str": "a string", "bool": "true or false", "list": "a list", "dict": "an object",
              "text": "a string or a number"}


class BadInput(Exception):
    pass


def _is(v, kind):
    if kind == "num":
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    if kind == "text":
        return isinstance(v, str) or (isinstance(v, (int, float)) and not isinstance(v, bool))
    return isinstance(v, {"str": str, "bool": bool, "list": list, "dict": dict}[kind])


def _check(obj, part, where, path):
    """Raises BadInput naming the file and key when obj lacks a required key or holds a value of the wrong type."""
    if not isinstance(obj, dict):
        raise BadInput(f"{path}: {where or 'top level'}: expected an object, got {json.dumps(obj)[:40]}")
    required, optional = SCHEMA[part]
    for key, kind in list(required.items()) + list(optional.items()):
        at = f"{where}.{key}" if where else key
        if key not in obj:
            if key in required:
                raise BadInput(f'{path}: {where + ": " if where else ""}missing key "{key}"')
            continue
        v = obj[key]
        if v is None:
            if kind.endswith("!"):
                raise BadInput(f"{path}: {at}: is null; expected {TYPE_WORDS[kind[:-1]]}")
            continue
        if not _is(v, kind.rstrip("!")):
            raise BadInput(f"{path}: {at}: expected {TYPE_WORDS[kind.rstrip('!')]} or null, "
                           f"got {json.dumps(v)[:40]}")


def _one_of(v, allowed, at, path):
    if v is not None and v not in allowed:
        raise BadInput(f"{path}: {at}: {json.dumps(v)[:40]} is not one of " + "|".join(allowed))


def load(folder):
    """The checked contents of folder/validation.json; BadInput says what is wrong."""
    path = os.path.join(folder, "validation.json")
    if not os.path.isdir(folder):
        raise BadInput(f"{folder}: no such folder")
    if not os.path.isfile(path):
        raise BadInput(f"{path}: no such file")
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}: malformed JSON at line {e.lineno}, column {e.colno}: {e.msg}")
    except (OSError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: cannot read: {e}")
    _check(data, "top", "", path)
    for part in ("datasets", "strength", "creep", "static_fatigue", "laws", "checks"):
        for i, item in enumerate(data.get(part) or []):
            _check(item, part, f"{part}[{i}]", path)
    for i, r in enumerate(data.get("creep") or []):
        for e in ENGINES:
            if r.get(e) is not None:
                _check(r[e], "creep_lab" if e == "lab" else "creep_engine", f"creep[{i}].{e}", path)
    for e, env in (data.get("envelopes") or {}).items():
        _one_of(e, ENGINES, f"envelopes.{e}", path)
        if env is not None:
            _check(env, "envelope", f"envelopes.{e}", path)
    for i, law in enumerate(data.get("laws") or []):
        _one_of(law["engine"], ENGINES, f"laws[{i}].engine", path)
        for sub in ("monkman_grant", "minimum_time", "semi_log"):
            if law.get(sub) is not None:
                _check(law[sub], sub, f"laws[{i}].{sub}", path)
    for i, c in enumerate(data["checks"]):
        _one_of(c["status"], STATUSES, f"checks[{i}].status", path)
    _check(data["summary"], "summary", "summary", path)
    return data


# ---- formatting ------------------------------------------------------------------------------------------

def esc(x):
    return html.escape(str(x))


def fmt(v, digits=4):
    """A number to `digits` significant figures (3 for exponents), '—' for null; text is returned as it is."""
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, str):
        return v or "—"
    if not math.isfinite(v):
        return "—"
    if v == 0:
        return "0"
    a = abs(v)
    if 1e-3 <= a < 1e5:
        s = f"{v:.{digits}g}"
        if "e" in s:  # .4g of 10000..99999 is exponential; write it whole
            s = f"{v:.0f}"
        return s
    m, e = f"{v:.{digits - 1}e}".split("e")
    m = m.rstrip("0").rstrip(".") if "." in m else m
    return f"{m}e{int(e)}"


def fmt_mpa(v):
    return fmt(v / MPA) if isinstance(v, (int, float)) and not isinstance(v, bool) else "—"


def csv_value(v, column):
    """A cell of checks.csv, written as `rockcreep validate` writes DIR/checks.csv: numbers to 6 significant
    figures, the pass columns as pass/fail, null as empty."""
    if v is None:
        return ""
    if column in ("dem_pass", "fem_pass"):
        return "pass" if v is True else "fail" if v is False else str(v)
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return "%.6g" % v
    return str(v)


def table_html(head, rows, cls="", raw_cols=()):
    """head: column titles (a list of (title, colspan) rows for a two-row head); rows of cells, each a value
    or a (value, css class) pair; cells in raw_cols are already HTML."""
    heads = head if head and isinstance(head[0], list) else [[(h, 1) for h in head]]
    out = [f'<table class="{esc(cls)}"><thead>']
    for hr in heads:
        out.append("<tr>" + "".join(f'<th colspan="{n}">{esc(h)}</th>' if n > 1 else f"<th>{esc(h)}</th>"
                                    for h, n in hr) + "</tr>")
    out.append("</thead><tbody>")
    for r in rows:
        cells = []
        for i, c in enumerate(r):
            c, css = c if isinstance(c, tuple) else (c, "")
            text = c if i in raw_cols else esc(c)
            cells.append(f'<td class="{esc(css)}">{text}</td>' if css else f"<td>{text}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


# ---- page parts ------------------------------------------------------------------------------------------

def sources(data):
    """[(source text, [dataset names])], each distinct source once, in the order the datasets name them."""
    out = []
    for d in data.get("datasets") or []:
        s = d.get("source") or "source not stated"
        for entry in out:
            if entry[0] == s:
                entry[1].append(d.get("name"))
                break
        else:
            out.append((s, [d.get("name")]))
    return out


def metadata_html(data, folder, report_dir):
    def link(rel):
        target = os.path.join(folder, rel)
        href = os.path.relpath(os.path.abspath(target), os.path.abspath(report_dir))
        return f'<a href="{esc(href)}"><code>{esc(rel)}</code></a>'
    fem_built = data.get("fem_built")
    seeds = data.get("seeds") or []
    rows = [("Specimen", esc(data.get("specimen") or "—")),
            ("Packing seeds", esc(", ".join(str(s) for s in seeds) if seeds else "—")),
            ("Tool", esc(data.get("tool") or "—")),
            ("Validation run", esc(data.get("date") or "—")
             + (" (quick: reduced suite)" if data.get("quick") else "")),
            ("Suite", f"<code>{esc(data.get('suite') or '—')}</code>"
             + (f" from <code>{esc(data['suite_file'])}</code>" if data.get("suite_file") else "")),
            ("DEM material (calibrated)", link(data["material"]) if data.get("material") else "—"),
            ("FEM material (fitted)", (link(data["fem_material"]) if data.get("fem_material")
                                       else "— (FEM not built: the FEM columns are empty)" if fem_built is False
                                       else "—")
             + (f" <span class=meta>({esc(data['fem_note'])})</span>" if data.get("fem_note") else ""))]
    return table_html(("", ""), [((k, "key"), v) for k, v in rows], "meta", raw_cols=(1,))


def datasets_html(data):
    refs = sources(data)
    num = {s: i + 1 for i, (s, _) in enumerate(refs)}
    rows = []
    for d in data.get("datasets") or []:
        s = d.get("source") or "source not stated"
        rows.append((d.get("name") or "—", d.get("kind") or "—", d.get("role") or "—",
                     fmt(d.get("tests")) if d.get("tests") is not None else "—",
                     f"<code>{esc(d['file'])}</code>" if d.get("file") else "—",
                     f'<a href="#src{num[s]}">[{num[s]}]</a>'))
    out = [table_html(("dataset", "kind", "role", "tests", "file", "source"), rows, "datasets", raw_cols=(4, 5))]
    out.append("<ol class=sources>" + "".join(f'<li id="src{i + 1}">{esc(s)} <span class=meta>(dataset'
                                              f'{"s" if len(names) > 1 else ""} {esc(", ".join(map(str, names)))})'
                                              "</span></li>" for i, (s, names) in enumerate(refs)) + "</ol>")
    return "\n".join(out)


def status_class(status):
    return {"pass": "st-pass", "fail": "st-fail", "not reached": "st-reached"}.get(status, "st-grey")


def counts(checks):
    out = {s: 0 for s in STATUSES}
    for c in checks:
        out[c["status"]] += 1
    return out


def summary_html(data):
    s, n = data["summary"], counts(data["checks"])
    parts = [(f"{fmt(s['passed'])} passed", "st-pass"), (f"{fmt(s['failed'])} failed", "st-fail"),
             (f"{fmt(s['not_reached'])} not reached", "st-reached"), (f"{fmt(s['not_run'])} not run", "st-grey")]
    line = (f"<p class=summary><b>{fmt(s['checks'])} checks:</b> "
            + " ".join(f'<span class="chip {c}">{esc(t)}</span>' for t, c in parts)
            + (f"; {n['info']} information row{'s' if n['info'] != 1 else ''} without a verdict" if n["info"] else "")
            + ".</p>")
    engines = [(name, s.get(k + "_passed"), s.get(k + "_checked")) for name, k in (("DEM", "dem"), ("FEM", "fem"))]
    engines = [(name, p, c) for name, p, c in engines if isinstance(c, (int, float)) and c > 0]
    if engines:
        line += ("<p>Within tolerance, engine by engine (a row passes only when every engine checked does): "
                 + "; ".join(f"{name} {fmt(p)} of {fmt(c)}" for name, p, c in engines) + ".</p>")
    mismatch = [k for k, st in (("passed", "pass"), ("failed", "fail"), ("not_reached", "not reached"),
                                ("not_run", "not run")) if s[k] != n[st]]
    if s["checks"] not in (len(data["checks"]), len(data["checks"]) - n["info"]):
        mismatch.append("checks")
    if mismatch:
        line += ("<p class=warn>The summary's counts (" + esc(", ".join(mismatch)) + ") differ from the rows of the "
                 f"table below ({n['pass']} pass, {n['fail']} fail, {n['not reached']} not reached, "
                 f"{n['not run']} not run, {n['info']} info).</p>")
    return line


def verdict(v):
    return {True: ("✓", "ok"), False: ("✗", "bad")}.get(v, ("—", ""))


def checks_html(data):
    rows = []
    for c in data["checks"]:
        rows.append((c.get("group") or "—", c["quantity"], c.get("test") if c.get("test") is not None else "—",
                     c.get("unit") or "—", (fmt(c.get("lab")), "n"), (fmt(c.get("dem")), "n"),
                     (fmt(c.get("fem")), "n"), (fmt(c.get("dem_error")), "nw"), (fmt(c.get("fem_error")), "nw"),
                     (fmt(c.get("tolerance")), "nw"), verdict(c.get("dem_pass")), verdict(c.get("fem_pass")),
                     (c["status"], "status " + status_class(c["status"])), (c.get("note") or "", "note")))
    return table_html(("group", "quantity", "test", "unit", "lab", "DEM", "FEM", "DEM error", "FEM error",
                       "tolerance", "DEM pass", "FEM pass", "status", "note"), rows, "checks")


def laws_html(data):
    laws = data.get("laws") or []
    if not laws:
        return "<p class=meta>No empirical creep law: no engine has two or more creep tests.</p>"
    rows = []
    order = {e: i for i, e in enumerate(ENGINES)}
    for law in sorted(laws, key=lambda w: order[w["engine"]]):
        mg, mt, sl = law.get("monkman_grant") or {}, law.get("minimum_time") or {}, law.get("semi_log") or {}
        rng = (f"{fmt(mt.get('min_ratio'), 3)}–{fmt(mt.get('max_ratio'), 3)}"
               if mt.get("min_ratio") is not None or mt.get("max_ratio") is not None else "—")
        rows.append((vfig.NAME[law["engine"]], (fmt(law.get("tests")), "n"),
                     (fmt(mg.get("constant"), 3), "n"), (fmt(mg.get("log10_spread"), 3), "n"),
                     (fmt(mg.get("exponent"), 3), "n"), (fmt(mg.get("tests")), "n"),
                     (fmt(mt.get("mean_ratio"), 3), "n"), (rng, "n"), (fmt(mt.get("log_slope"), 3), "n"),
                     (fmt(mt.get("tests")), "n"),
                     (fmt(sl.get("slope_per_mpa"), 3), "n"), (fmt(sl.get("r_squared"), 3), "n"),
                     (fmt(sl.get("tests")), "n")))
    head = [[("", 1), ("", 1), ("Monkman–Grant: t_f · ε̇_min^m = C", 4),
             ("time of the minimum rate: t_min / t_f", 4),
             ("semi-log: log10 ε̇_min against σ1", 3)],
            [("engine", 1), ("tests", 1), ("C", 1), ("spread (decades)", 1), ("exponent m", 1), ("tests", 1),
             ("mean", 1), ("range", 1), ("log slope", 1), ("tests", 1),
             ("slope (decades per MPa)", 1), ("R²", 1), ("tests", 1)]]
    return (table_html(head, rows, "laws") +
            "<p class=meta>Each law is fitted on one engine's creep tests. Spread: the scatter of log10 C over "
            "the tests. Log slope: the slope of log t_min against log t_f. “—”: the engine has too few tests "
            "with the values that law needs.</p>")


def figures_html(figs):
    out = []
    for i, (key, title, name, text) in enumerate(figs):
        label = f"Figure {chr(ord('a') + i)}"
        if name:
            out.append(f'<figure id="{esc(key)}"><img src="figures/{esc(name)}" alt="{esc(title)}">'
                       f"<figcaption><b>{label}. {esc(title)}.</b> {esc(text)}</figcaption></figure>")
        else:
            out.append(f'<p class="meta skipped" id="{esc(key)}"><b>{label}. {esc(title)}:</b> not drawn. '
                       f"{esc(text)}</p>")
    return "\n".join(out)


STYLE = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:14px}
th,td{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}
th{background:#f0f0f0}td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
table.meta td.key{font-weight:bold;background:#f7f7f7}table.meta thead{display:none}
td.ok{color:#176d17;font-weight:bold;text-align:center}td.bad{color:#b01c1c;font-weight:bold;text-align:center}
td.status{font-weight:bold;white-space:nowrap}td.nw{white-space:nowrap}td.note{min-width:11em}
table.checks{font-size:13px}
.st-pass{background:#cdebc5;color:#14531a}.st-fail{background:#f6c4c0;color:#8c1410}
.st-reached{background:#fde3a7;color:#7a4b00}.st-grey{background:#e4e4e4;color:#444}
.chip{padding:1px 7px;border-radius:3px;font-weight:bold}.summary{font-size:16px}
.warn{color:#8c1410;font-size:14px}ol.sources{font-size:14px}
figure{margin:2em 0}img{max-width:100%;border:1px solid #ddd}figcaption{font-size:14px;color:#444;max-width:800px}
.meta{color:#555;font-size:14px}"""


def write_csv(data, path):
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for c in data["checks"]:
            w.writerow([csv_value(c.get(k), k) for k in CSV_COLUMNS])


def write_report(a, data, part):
    json_path = os.path.join(a.dir, "validation.json")
    figs = vfig.draw_all(data, part)
    write_csv(data, os.path.join(part, "checks.csv"))
    title = data.get("title") or f"Validation: {data.get('suite') or os.path.basename(os.path.abspath(a.dir))}"
    body = [f"<h1>{esc(title)}</h1>",
            "<p class=meta>Validation report made " + esc(datetime.datetime.now().strftime("%Y-%m-%d %H:%M"))
            + (f" by rockcreep {esc(a.version)}" if a.version else "")
            + f" from <code>{esc(os.path.abspath(json_path))}</code>.</p>",
            metadata_html(data, a.dir, a.out),
            "<h2>Datasets and their sources</h2>", datasets_html(data),
            "<h2>Checks</h2>", summary_html(data), checks_html(data),
            "<p class=meta>Values in each row's unit. Error: the engine's value against the lab's, as the "
            "validation states it; ✓/✗: within the tolerance or not; —: not checked for that engine. The table "
            "as data: <a href=\"checks.csv\"><code>checks.csv</code></a>.</p>",
            "<h2>Empirical creep laws</h2>", laws_html(data),
            "<h2>Figures</h2>", figures_html(figs)]
    with open(os.path.join(part, "index.html"), "w", encoding="utf-8") as f:
        f.write(f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{esc(title)}</title>"
                f"<style>{STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    return figs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", help="the folder `rockcreep validate` wrote (holds validation.json)")
    ap.add_argument("--out", required=True, help="report folder to write")
    ap.add_argument("--version", default="", help="rockcreep version making the report")
    a = ap.parse_args(argv)
    try:
        data = load(a.dir)
    except BadInput as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    out = a.out.rstrip("/") or a.out
    part = out + ".part"
    if os.path.exists(part):
        shutil.rmtree(part)
    os.makedirs(os.path.join(part, "figures"))
    try:
        figs = write_report(a, data, part)
        if os.path.exists(out):
            shutil.rmtree(out)
        os.rename(part, out)
    except BaseException:
        shutil.rmtree(part, ignore_errors=True)
        raise
    drawn = sum(1 for f in figs if f[2])
    print(f"validation report: {len(data['checks'])} checks, {drawn} of {len(figs)} figures -> "
          f"{os.path.join(out, 'index.html')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
