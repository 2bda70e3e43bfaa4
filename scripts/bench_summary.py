#!/usr/bin/python3
"""Summarises the CSVs of `torsobench bench-pairs` and scripts/bench_open3d.py.

Per method: the median rotation / translation error over the pairs, the views within 2 deg and
10 mm, the median over the pairs of each pair's minimum and median time over the repeats, the
kNN lower bound and the time over it, the median iteration count and the iteration-cap hits.
--ratio A/B adds, per pair, A's minimum time over B's, and their median over the pairs; A or B
may be a pattern (O3D_*), which takes per pair the fastest of the methods it matches.
--per-pair prints one line per pair and method; --histogram the iteration counts per method,
binned (the last bin is the iteration cap's when a run hit it).
"""
import argparse
import csv
import fnmatch
import math
import statistics as st
import sys


def fnum(s):
    try:
        return float(s)
    except ValueError:
        return math.nan


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--ratio", action="append", default=[], help="A/B (repeatable)")
    ap.add_argument("--per-pair", action="store_true")
    ap.add_argument("--histogram", action="store_true")
    a = ap.parse_args()
    rows = []
    for f in a.csv:
        with open(f, newline="") as h:
            rows += list(csv.DictReader(h))
    if not rows:
        sys.exit("bench_summary: no rows")
    methods = list(dict.fromkeys(r["method"] for r in rows))
    runs = {}  # (method, pair) -> rows
    for r in rows:
        runs.setdefault((r["method"], r["pair"]), []).append(r)
    pairs = sorted({r["pair"] for r in rows})

    def tmin(m, p):
        return min(fnum(r["time_ms"]) for r in runs[(m, p)])

    print(f"{len(pairs)} pairs; times in ms, over the repeats per pair, then the median over pairs")
    print(f"{'method':<14}{'rot med':>9}{'trans med':>10}{'<=2deg/10mm':>12}{'t min':>9}"
          f"{'t median':>10}{'kNN bound':>10}{'t/bound':>8}{'iter':>6}{'at cap':>7}{'repeats':>8}")
    for m in methods:
        ps = [p for p in pairs if (m, p) in runs]
        first = [runs[(m, p)][0] for p in ps]  # errors and iterations repeat exactly
        rot = [fnum(r["rotation_error_deg"]) for r in first]
        tr = [fnum(r["translation_error_mm"]) for r in first]
        good = sum(1 for x, y in zip(rot, tr) if x <= 2.0 and y <= 10.0)
        tmins = [tmin(m, p) for p in ps]
        tmeds = [st.median(fnum(r["time_ms"]) for r in runs[(m, p)]) for p in ps]
        bound = [st.median(fnum(r["knn_bound_ms"]) for r in runs[(m, p)]) for p in ps]
        over = [t / b for t, b in zip(tmeds, bound) if b > 0]
        its = [fnum(r["iterations"]) for r in first]
        cap = sum(1 for r in first if r["cap_hit"] == "true")
        nb = st.median(bound) if not any(math.isnan(b) for b in bound) else math.nan
        no = st.median(over) if over else math.nan
        ni = st.median(its) if not any(math.isnan(i) for i in its) else math.nan
        print(f"{m:<14}{st.median(rot):>9.3f}{st.median(tr):>10.2f}{good:>8}/{len(ps):<3}"
              f"{st.median(tmins):>9.1f}{st.median(tmeds):>10.1f}{nb:>10.1f}{no:>8.2f}"
              f"{ni:>6.0f}{cap:>7}{len(runs[(m, ps[0])]):>8}")
    def side(name):
        # A method, or a pattern (O3D_*): per pair, the fastest of the methods it matches.
        ms = [m for m in methods if fnmatch.fnmatchcase(m, name)]
        if not ms:
            sys.exit(f"bench_summary: --ratio: no method in the CSVs matches {name}")
        return lambda p: min((tmin(m, p) for m in ms if (m, p) in runs), default=math.nan)

    for ratio in a.ratio:
        x, y = ratio.split("/")
        fx, fy = side(x), side(y)
        common = [p for p in pairs if not math.isnan(fx(p)) and not math.isnan(fy(p))]
        per = [fx(p) / fy(p) for p in common]
        meds = st.median(fx(p) for p in common) / st.median(fy(p) for p in common)
        print(f"{x} / {y} (min times): per-pair median {st.median(per):.2f}x "
              f"(range {min(per):.2f}-{max(per):.2f}), ratio of medians {meds:.2f}x")
    if a.histogram:
        edges = [1, 6, 11, 21, 51, 101, 200]
        labels = [f"{lo}-{hi - 1}" for lo, hi in zip(edges, edges[1:])] + ["cap"]
        print(f"\niterations per run (first repeat){'':<3}" + "".join(f"{x:>8}" for x in labels))
        for m in methods:
            first = [runs[(m, p)][0] for p in pairs if (m, p) in runs]
            its = [(fnum(r["iterations"]), r["cap_hit"] == "true") for r in first]
            if any(math.isnan(i) for i, _ in its):
                continue
            counts = [0] * len(labels)
            for i, cap in its:
                if cap:
                    counts[-1] += 1
                    continue
                k = max(j for j, lo in enumerate(edges[:-1]) if i >= lo) if i >= 1 else 0
                counts[k] += 1
            print(f"{m:<36}" + "".join(f"{c:>8}" for c in counts))
    if a.per_pair:
        print(f"\n{'pair':<18}{'method':<14}{'rot':>8}{'trans':>8}{'t min':>9}{'t median':>10}"
              f"{'iter':>6}")
        for p in pairs:
            for m in methods:
                if (m, p) not in runs:
                    continue
                r0 = runs[(m, p)][0]
                tm = st.median(fnum(r["time_ms"]) for r in runs[(m, p)])
                print(f"{p:<18}{m:<14}{fnum(r0['rotation_error_deg']):>8.3f}"
                      f"{fnum(r0['translation_error_mm']):>8.2f}{tmin(m, p):>9.1f}{tm:>10.1f}"
                      f"{r0['iterations']:>6}")


if __name__ == "__main__":
    main()
