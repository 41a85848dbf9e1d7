#!/usr/bin/env python3
"""One row per volume, views and method of a capture range CSV (lfdrrDetectorBenchmark --csv with --starts): the
capture range (>= 95 % per 2 mm bin from 0) at final mTRE < 2 mm and < 1 mm, the success counts, the lowest bin's
success rate at < 1 mm, final mTRE, time and DRRs.
  /usr/bin/python3 benchmark/summarise_capture_range.py capture_range_wide.csv [highest initial mTRE, default 20]"""
import csv, sys, statistics as st
header = None
rows = []
for f in csv.reader(open(sys.argv[1])):
    if header is None:
        header = f
        continue
    if len(f) == len(header) + 1:  # "light field, pyramid auto" written unquoted
        f = f[:5] + [f[5] + "," + f[6]] + f[7:]
    r = dict(zip(header, f))
    if r.get('initial_mtre_mm'):
        rows.append(r)
groups = {}
for r in rows:
    groups.setdefault((r['volume'], r['views'], r['method']), []).append(r)
hi = float(sys.argv[2]) if len(sys.argv) > 2 else 20.0
print("| volume | views | method | starts | capture range at < 2 mm / < 1 mm | success < 2 mm | success < 1 mm | lowest bin at < 1 mm | median final mTRE (mm) | max final mTRE (mm) | median time (s) | max time (s) | median DRRs |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for key, g in groups.items():
    fin = [float(r['mtre_mm']) if not r['error'] else float('inf') for r in g]
    ini = [float(r['initial_mtre_mm']) for r in g]
    t = [float(r['seconds']) for r in g]
    d = [float(r['drrs']) for r in g]
    def inbin(i, b):
        return b <= i < b + 2 or (b + 2 >= hi - 1e-9 and i == hi)
    def capture(th):
        c, b = 0.0, 0.0
        while b < hi - 1e-9:
            sel = [f for i, f in zip(ini, fin) if inbin(i, b)]
            if not sel or sum(f < th for f in sel) < 0.95 * len(sel) - 1e-9:
                break
            c = b + 2
            b += 2
        return c
    lowest, b = 100.0, 0.0
    while b < hi - 1e-9:
        sel = [f for i, f in zip(ini, fin) if inbin(i, b)]
        if sel:
            lowest = min(lowest, 100.0 * sum(f < 1 for f in sel) / len(sel))
        b += 2
    n = len(g)
    print(f"| {key[0].split('_')[0]} | {key[1]} | {key[2]} | {n} | {capture(2):.0f} / {capture(1):.0f} mm | {sum(f<2 for f in fin)}/{n} | {sum(f<1 for f in fin)}/{n} | {lowest:.0f} % | {st.median(fin):.3f} | {max(fin):.3f} | {st.median(t):.2f} | {max(t):.2f} | {st.median(d):.0f} |")
