# Ratio table of the formation-shape series (experiments/README.md, "Formation shapes"):
# per scenario and robot-count stratum, runs, converged runs and the percentiles (linear
# interpolation) of the local runs' `ratio` column of a runs.csv. Usage: ratio_table.py RUNS.csv
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
def pct(v, p):
    v = sorted(v); k = (len(v) - 1) * p; f = int(k); c = min(f + 1, len(v) - 1)
    return v[f] + (v[c] - v[f]) * (k - f)
by = {}
for r in rows:
    if r["policy"] != "local": continue
    by.setdefault(r["scenario"], []).append(r)
print("| Scenario | robots | runs | converged | ratio p10 | p25 | median | p75 | p90 | avg | max |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for sc, rs in sorted(by.items()):
    nc = int(rs[0]["n_c"])
    bins = [(4, 16), (17, 80), (81, 200), (4, 200)] if nc == 4 else [(10, 40), (41, 100), (101, 200), (10, 200)]
    for lo, hi in bins:
        b = [r for r in rs if lo <= int(r["n"]) <= hi]
        if not b: continue
        conv = sum(r["converged"] == "true" for r in b)
        ratios = [float(r["ratio"]) for r in b if r["converged"] == "true" and r["ratio"] not in ("", "nan")]
        if not ratios: continue
        print(f"| {sc} | {lo}-{hi} | {len(b)} | {conv} | " + " | ".join(f"{pct(ratios,p):.2f}" for p in (0.1,0.25,0.5,0.75,0.9)) + f" | {statistics.mean(ratios):.2f} | {max(ratios):.2f} |")
