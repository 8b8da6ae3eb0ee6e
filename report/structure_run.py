"""What the figures of structure estimates share (report/estimate_figure.py, report/pillar_figure.py):
reading a run folder's summary.json and history.csv, and writing DIR/estimate.png in one step."""
import csv
import json
import os
import sys


def read_run(argv, script):
    """(DIR, summary, the history rows after t = 0) of the run folder in argv[1], or the exit status when
    there is none: 2 for bad arguments or a missing file, 1 for a history without a step."""
    if len(argv) != 2:
        print(f"usage: {script} DIR", file=sys.stderr)
        return 2
    d = argv[1]
    history, summary_path = os.path.join(d, "history.csv"), os.path.join(d, "summary.json")
    for f in (history, summary_path):
        if not os.path.isfile(f):
            print(f"{script}: {f} does not exist", file=sys.stderr)
            return 2
    with open(summary_path) as f:
        summary = json.load(f)
    with open(history) as f:
        rows = [r for r in csv.DictReader(f) if float(r["time_d"]) > 0]
    if not rows:
        print(f"{script}: no step after the start", file=sys.stderr)
        return 1
    return d, summary, rows


def save(fig, d):
    """DIR/estimate.png, written under another name and renamed (never half a file)."""
    out = os.path.join(d, "estimate.png")
    fig.savefig(out + ".part.png", dpi=120)
    os.replace(out + ".part.png", out)
