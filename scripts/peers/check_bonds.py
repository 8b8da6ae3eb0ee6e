"""Checks the exported bonded specimen (scripts/bench_peers.sh): every pair whose surface gap is within
rockcreep's bond gap tolerance (dem/genesis.cc: bond_gap_tolerance x Rmin) is in bonds.csv and no other, so
the peers, which bond bonds.csv's pairs, bond what rockcreep's genesis bonds. Also prints the gaps.
    /usr/bin/python3 scripts/peers/check_bonds.py DIR"""
import csv
import json
import math
import os
import sys
from collections import defaultdict

folder = sys.argv[1]
setup = json.load(open(os.path.join(folder, "setup.json")))
balls = [(float(r["x_m"]), float(r["y_m"]), float(r["z_m"]), float(r["radius_m"]))
         for r in csv.DictReader(open(os.path.join(folder, "specimen.csv")))]
exported = {(int(r["i"]), int(r["j"])) for r in csv.DictReader(open(os.path.join(folder, "bonds.csv")))}
tol = setup["bond_gap_tolerance_m"]
h = 2 * max(b[3] for b in balls) + tol
grid = defaultdict(list)
for k, (x, y, z, r) in enumerate(balls):
    grid[(math.floor(x / h), math.floor(y / h), math.floor(z / h))].append(k)
found, gaps = set(), []
for k, (x, y, z, r) in enumerate(balls):
    cx, cy, cz = math.floor(x / h), math.floor(y / h), math.floor(z / h)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                for m in grid.get((cx + dx, cy + dy, cz + dz), ()):
                    if m <= k:
                        continue
                    xm, ym, zm, rm = balls[m]
                    gap = math.sqrt((x - xm) ** 2 + (y - ym) ** 2 + (z - zm) ** 2) - r - rm
                    if gap <= tol:
                        found.add((k, m))
                        gaps.append(gap)
ok = found == exported and len(exported) == setup["genesis_bonds"]
gaps.sort()
over = sum(1 for g in gaps if g < 0)
print("check_bonds: %d balls; pairs with gap <= %.3g um: %d; bonds.csv: %d; genesis reported %d: %s"
      % (len(balls), tol * 1e6, len(found), len(exported), setup["genesis_bonds"], "same" if ok else "DIFFERENT"))
if gaps:
    q = lambda f: gaps[min(len(gaps) - 1, int(f * len(gaps)))] * 1e6
    print("check_bonds: bonded pairs overlapping %d, across a gap %d; gap (um) min %.3g, median %.3g, 90%% %.3g, "
          "max %.3g" % (over, len(gaps) - over, q(0), q(0.5), q(0.9), q(1.0)))
sys.exit(0 if ok else 1)
