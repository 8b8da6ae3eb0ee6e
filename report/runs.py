"""Run folders of a study: loading, and sorting each run into the seed's programme by what it did.

A run folder (coupling/README.md, "Run folder") holds case.yaml (the resolved case, SI with units),
summary.json, histories.h5 and cracks.h5. A run's kind comes from its protocol, so the report works on
any set of run folders, whether a study made them or a user did by hand:

    strength         an optional confine, then a strain-controlled ramp      (UCS at sigma3 = 0, triaxial)
    creep            a stress ramp then one hold, no confinement             (single-stage uniaxial creep)
    triaxial_creep   a confine, a stress ramp, then one hold
    multistage_step  two or more holds, never unloaded
    load_unload      two or more holds with unloading between them
    psc_sensitivity  a single-stage creep run that study.json puts in a group named `psc*` or `table1*`,
                     or whose name says so (psc_scheme_3, table1_3): the seed's Table 1 schemes
"""

import json
import math
import os
import re

import numpy as np
import yaml


def quantity(text):
    """'4.74e7 Pa' -> 47400000.0 (resolved case files are SI); numbers pass through."""
    if isinstance(text, (int, float)):
        return float(text)
    return float(str(text).split()[0])


class Run:
    def __init__(self, folder, study_entry=None):
        self.folder = folder
        self.name = os.path.basename(os.path.normpath(folder))
        with open(os.path.join(folder, "case.yaml")) as f:
            self.case = yaml.safe_load(f)
        with open(os.path.join(folder, "summary.json")) as f:
            self.summary = json.load(f)
        self.study = study_entry or {}
        self.name = self.case.get("name", self.name)
        self.seed = int(self.case.get("specimen", {}).get("seed", 1))
        material = self.case.get("material", {})
        self.material_name = material.get("name", "")
        psc = material.get("psc", {})
        self.psc = (quantity(psc.get("beta1", 0)), quantity(psc.get("beta2", 0)),
                    quantity(psc.get("activation_stress", 0)))
        self.ucs_reference = quantity(self.case["ucs"]) if "ucs" in self.case else \
            quantity(material.get("reference_ucs", 0))
        self.status = self.summary.get("status", "")
        self._hist = None
        self._cracks = None
        self._classify()

    # ---- what the run did -----------------------------------------------------------------------------
    def _classify(self):
        stages = []
        for entry in self.case.get("protocol", []):
            (kind, params), = entry.items()
            stages.append((kind, params or {}))
        self.stages = stages
        self.confinement = 0.0
        for kind, p in stages:
            if kind == "confine":
                self.confinement = quantity(p.get("pressure", 0))
        holds = [p for k, p in stages if k == "hold"]
        unloads = [p for k, p in stages if k == "unload"]
        strain_ramps = [p for k, p in stages if k == "ramp" and "axial_strain_rate" in p]
        self.hold_stresses = [quantity(p["axial_stress"]) for p in holds if "axial_stress" in p]
        group = str(self.study.get("group") or self.study.get("entry") or "")
        named_psc = re.match(r"^(psc|table1)", group) or re.match(r"^(psc_scheme|table1)", self.name)
        if strain_ramps and not holds:
            self.kind = "strength"
        elif len(holds) == 1 and self.confinement == 0:
            self.kind = "psc_sensitivity" if named_psc else "creep"
        elif len(holds) == 1:
            self.kind = "triaxial_creep"
        elif len(holds) > 1:
            self.kind = "load_unload" if unloads else "multistage_step"
        else:
            self.kind = "other"
        self.hold_stress = self.hold_stresses[-1] if self.hold_stresses else 0.0
        self.level = self.hold_stress / self.ucs_reference if self.ucs_reference > 0 else 0.0

    @property
    def failed(self):
        return self.status == "failed"

    @property
    def time_to_failure(self):
        v = self.summary.get("time_to_failure_s")
        return v if (v is not None and v > 0) else None

    def value(self, key, default=None):
        v = self.summary.get(key, default)
        return default if v is None else v

    # ---- data ------------------------------------------------------------------------------------------
    def history(self):
        """The DEM history as a dict of numpy arrays (one per column)."""
        if self._hist is None:
            import h5py
            with h5py.File(os.path.join(self.folder, "histories.h5"), "r") as f:
                g = f["dem"]
                self._hist = {c: g[c][:] for c in g.attrs["columns"]}
        return self._hist

    def cracks(self):
        if self._cracks is None:
            import h5py
            path = os.path.join(self.folder, "cracks.h5")
            if not os.path.exists(path):
                self._cracks = {}
            else:
                with h5py.File(path, "r") as f:
                    g = f["cracks"]
                    self._cracks = {c: g[c][:] for c in g.attrs["columns"]}
        return self._cracks

    def hold(self, stage_index=None):
        """Samples of one hold stage (the last hold by default): creep time from the hold's start."""
        h = self.history()
        hold_stages = [i for i, (k, _) in enumerate(self.stages) if k == "hold"]
        if not hold_stages:
            return None
        s = hold_stages[-1] if stage_index is None else stage_index
        m = h["stage"] == s
        if m.sum() < 2:
            return None
        out = {c: v[m] for c, v in h.items()}
        out["t"] = out["creep_time"] - out["creep_time"][0]
        return out

    def hold_positive(self, stage_index=None):
        """The hold's samples after its start (t > 0), for log time axes."""
        h = self.hold(stage_index)
        if h is None:
            return None
        m = h["t"] > 0
        return {c: v[m] for c, v in h.items()} if m.sum() >= 2 else None


def load_runs(directory):
    """Every run folder under `directory` (itself, its children and grandchildren) with a summary."""
    entries = {}
    study = os.path.join(directory, "study.json")
    if os.path.exists(study):
        with open(study) as f:
            data = json.load(f)
        for c in data.get("cases", []):
            if "name" in c:
                entries[c["name"]] = c
    runs = []
    for root, dirs, files in os.walk(directory):
        depth = os.path.relpath(root, directory).count(os.sep) + (root != directory)
        if depth > 2:
            dirs[:] = []
            continue
        dirs.sort()
        if "summary.json" in files and "case.yaml" in files:
            name = os.path.basename(os.path.normpath(root))
            try:
                runs.append(Run(root, entries.get(name)))
            except (OSError, ValueError, KeyError, yaml.YAMLError) as e:
                print(f"report: skipping {root}: {e}")
    return [r for r in runs if r.case.get("engine", "dem") in ("dem", "both")]


def group_by(runs, key):
    out = {}
    for r in runs:
        out.setdefault(key(r), []).append(r)
    return out


def stats(values):
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return None
    a = np.array(v, dtype=float)
    return {"n": len(a), "mean": float(a.mean()), "sd": float(a.std(ddof=1)) if len(a) > 1 else 0.0,
            "min": float(a.min()), "max": float(a.max())}


def geometric_mean(values):
    v = [x for x in values if x is not None and x > 0]
    return float(np.exp(np.mean(np.log(v)))) if v else None
