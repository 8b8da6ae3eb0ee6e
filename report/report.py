"""rockcreep report: figures and tables after Xu et al. (2024) from a folder of run folders.

    /usr/bin/python3 report/report.py RUNS_DIR --out REPORT_DIR [--version V]

(`rockcreep report RUNS_DIR --out REPORT_DIR` calls this.) Writes REPORT_DIR/index.html, figures/*.png,
and tables.json (the headline, ensemble and findings tables as data, for tests and other tools).
"""

import argparse
import csv
import datetime
import html
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import figures  # noqa: E402
import tables  # noqa: E402
from runs import load_runs  # noqa: E402

DATA = os.path.join(os.path.dirname(HERE), "validation", "data")
MPA = 1e6


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def lab_data():
    lab = {"ucs": 47.27 * MPA, "youngs_modulus": 12.4e9, "poisson_ratio": 0.29}
    for row in read_csv(os.path.join(DATA, "seed", "reference_results.csv")):
        if row["source"] == "lab":
            f = {"MPa": MPA, "GPa": 1e9}.get(row["unit"], 1.0)
            key = {"uniaxial_compressive_strength": "ucs"}.get(row["quantity"], row["quantity"])
            lab[key] = float(row["value"]) * f
    b = read_csv(os.path.join(DATA, "lab", "berea_sandstone_triaxial_bernabe_brace1990.csv"))
    lab["berea"] = ([float(r["sig3_eff_MPa"]) for r in b], [float(r["sig1_eff_MPa"]) for r in b])
    d = read_csv(os.path.join(DATA, "lab", "darley_dale_murrell_peak_stress_vs_pore_pressure_digitized.csv"))
    lab["darley_dale"] = ([float(r["sig3_eff_MPa"]) for r in d], [float(r["sig1_eff_MPa"]) for r in d])
    return lab


def seed_rates():
    """{level: (axial, lateral)} secondary creep rates of the seed's DEM."""
    out = {}
    for row in read_csv(os.path.join(DATA, "seed", "reference_results.csv")):
        if row["quantity"] in ("axial_creep_strain_rate", "lateral_creep_strain_rate"):
            lvl = round(float(row["condition"].split("%")[0]) / 100, 2)
            a, l = out.get(lvl, (None, None))
            if row["quantity"].startswith("axial"):
                a = float(row["value"])
            else:
                l = float(row["value"])
            out[lvl] = (a, l)
    return out


def table1():
    rows = read_csv(os.path.join(DATA, "seed", "table1_psc_sensitivity.csv"))
    schemes = [(float(r["beta1_m_per_s"]), float(r["beta2"]), float(r["sigma_a_MPa"]) * MPA) for r in rows]
    # The base scheme: the values each one-at-a-time series shares (scheme 9 = 15 = 3).
    return {"schemes": schemes, "base": (10e-15, 21.0, 10 * MPA)}


def esc(x):
    return html.escape(str(x))


def table_html(head, rows, cls=""):
    out = [f'<table class="{cls}"><thead><tr>' + "".join(f"<th>{esc(h)}</th>" for h in head) + "</tr></thead><tbody>"]
    for r in rows:
        css = ""
        if "agrees" in r:
            css = ' class="ok"'
        elif "differs" in r:
            css = ' class="bad"'
        out.append(f"<tr{css}>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def provenance(runs):
    materials = sorted({r.material_name for r in runs})
    files = set()
    for r in runs:
        with open(os.path.join(r.folder, "case.yaml")) as f:
            for line in f:
                if line.startswith("material:") and "# from" in line:
                    files.add(line.split("# from", 1)[1].strip())
    versions = sorted({str(r.summary.get("code_version", "")) for r in runs} - {""})
    return materials, sorted(files), versions


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", help="folder of run folders (a study's --out)")
    ap.add_argument("--out", required=True, help="report folder to write")
    ap.add_argument("--version", default="", help="rockcreep version making the report")
    a = ap.parse_args(argv)
    if not os.path.isdir(a.runs):
        print(f"rockcreep: report: error: {a.runs}: no such folder", file=sys.stderr)
        return 2
    runs = load_runs(a.runs)
    if not runs:
        print(f"rockcreep: report: error: {a.runs}: no DEM run folder (case.yaml + summary.json) in it or "
              "below it", file=sys.stderr)
        return 2
    part = a.out.rstrip("/") + ".part"
    if os.path.exists(part):
        import shutil
        shutil.rmtree(part)
    os.makedirs(os.path.join(part, "figures"))
    try:
        return write_report(a, runs, part)
    except BaseException:
        import shutil
        shutil.rmtree(part, ignore_errors=True)
        raise


def write_report(a, runs, part):
    lab, rates, t1 = lab_data(), seed_rates(), table1()
    kinds = {}
    for r in runs:
        kinds[r.kind] = kinds.get(r.kind, 0) + 1
    print("report: " + ", ".join(f"{n} {k}" for k, n in sorted(kinds.items())) + " runs")
    figs = figures.draw_all(runs, part, lab, rates, t1)
    head = tables.headline(runs, lab, rates)
    ens = tables.ensembles(runs)
    find = tables.findings(runs)
    materials, material_files, versions = provenance(runs)
    with open(os.path.join(part, "tables.json"), "w") as f:
        json.dump({"headline": [dict(zip(("quantity", "rockcreep", "reference", "source"), r)) for r in head],
                   "ensembles": [{"quantity": q, **s, "seeds": seeds} for q, s, seeds in ens],
                   "findings": [dict(zip(("finding", "seed", "measured", "verdict", "why"), r)) for r in find],
                   "figures": [name for _, (name, _) in figs],
                   "runs": [{"name": r.name, "kind": r.kind, "status": r.status, "seed": r.seed,
                             "folder": os.path.relpath(r.folder, a.runs)} for r in runs],
                   "materials": materials, "material_files": material_files,
                   "code_versions": versions, "report_version": a.version}, f, indent=2)
    body = []
    body.append(f"<h1>rockcreep report: {esc(os.path.basename(os.path.abspath(a.runs)))}</h1>")
    body.append("<p class=meta>Made " + esc(datetime.datetime.now().strftime("%Y-%m-%d %H:%M")) +
                f" by rockcreep {esc(a.version)} from {len(runs)} DEM runs in <code>{esc(os.path.abspath(a.runs))}"
                "</code>.<br>Material: " + esc(", ".join(materials)) +
                (" (" + ", ".join(f"<code>{esc(m)}</code>" for m in material_files) + ")" if material_files else "") +
                ". Runs made by " + esc(", ".join(versions) if versions else "a rockcreep that did not record its version") +
                ". Reference: Xu et al. (2024), PFC3D + PSC on a sandstone; lab values of its §3.2.</p>")
    body.append("<h2>Headline numbers beside the seed's</h2>")
    body.append(table_html(("quantity", "rockcreep", "seed / lab", "source"), head))
    body.append("<h2>The seed's findings, checked</h2>")
    body.append(table_html(("finding", "the seed", "measured here", "", "why it differs"), find, "findings"))
    if ens:
        body.append("<h2>Scatter over packing seeds</h2>")
        body.append(table_html(("quantity", "n", "mean", "sd", "min", "max", "seeds"),
                               [(q, s["n"], tables._fmt(s["mean"]), tables._fmt(s["sd"], 2), tables._fmt(s["min"]),
                                 tables._fmt(s["max"]), ", ".join(map(str, seeds))) for q, s, seeds in ens]))
    body.append("<h2>Figures</h2>")
    for key, (name, caption) in figs:
        body.append(f'<figure id="{esc(key)}"><img src="figures/{esc(name)}" alt="{esc(caption)}">'
                    f"<figcaption>{esc(caption)}</figcaption></figure>")
    missing = [k for k in figures.ALL if k not in {k for k, _ in figs}]
    if missing:
        body.append("<p class=meta>Not drawn (no runs of that kind in this folder): " + esc(", ".join(missing)) + "</p>")
    body.append("<h2>Runs</h2>")
    body.append(table_html(("run", "kind", "seed", "status", "t_f (s)", "UCS / peak (MPa)", "cracks"),
                           [(r.name, r.kind, r.seed, r.status, tables._fmt(r.time_to_failure),
                             tables._fmt((r.value("ucs_pa", 0) or r.value("peak_axial_stress_pa", 0)) / MPA),
                             r.value("cracks_total", 0)) for r in sorted(runs, key=lambda r: (r.kind, r.name))]))
    style = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:14px}th,td{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}
th{background:#f0f0f0}tr.ok td:nth-child(4){color:#176d17;font-weight:bold}tr.bad td:nth-child(4){color:#b01c1c;font-weight:bold}
figure{margin:2em 0}img{max-width:100%;border:1px solid #ddd}figcaption{font-size:14px;color:#444}.meta{color:#555;font-size:14px}"""
    with open(os.path.join(part, "index.html"), "w") as f:
        f.write(f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>rockcreep report</title>"
                f"<style>{style}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")
    if os.path.exists(a.out):
        import shutil
        shutil.rmtree(a.out)
    os.rename(part, a.out)
    print(f"report: {len(figs)} figures, {len(head)} headline rows, {len(find)} findings -> "
          f"{os.path.join(a.out, 'index.html')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
