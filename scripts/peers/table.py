"""The table of scripts/bench_peers.sh from its results.txt (one measurement a line:
"round=R <code> threads=T balls=B bonds=K steps=N wall_s=S psps=P platen_force_N=F bonds_after=K2").
rockcreep's ratio to a row is rockcreep's particle-steps/s on the same thread count in the same round over the
row's.    /usr/bin/python3 scripts/peers/table.py results.txt"""
import sys

rows = []
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) < 3:
        continue
    row = {"round": int(f[0].split("=")[1]), "code": f[1]}
    for kv in f[2:]:
        k, v = kv.split("=")
        row[k] = float(v)
    rows.append(row)
ref = {(r["round"], int(r["threads"])): r["psps"] for r in rows if r["code"] == "rockcreep"}
print("| round | code | threads | balls | bonds | steps | wall s | particle-steps/s | rockcreep's ratio "
      "| platen force N | bonds after |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    t = int(r["threads"])
    mine = ref.get((r["round"], t))
    ratio = "%.2f" % (mine / r["psps"]) if mine else "-"
    label = r["code"] + (" (workers)" if r["code"] == "esys" else "")
    print("| %d | %s | %d | %d | %d | %d | %.2f | %.3g | %s | %.4g | %d |"
          % (r["round"], label, t, r["balls"], r["bonds"], r["steps"], r["wall_s"], r["psps"], ratio,
             r["platen_force_N"], r["bonds_after"]))
