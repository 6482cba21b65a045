#!/usr/bin/env python3
"""Who reaches an error first, over several runs of one `gpm study` (docs/accuracy.md).

Usage: envelope.py RUN1/study.csv RUN2/study.csv ...

The runs differ only in wall time (fixed seeds give the same images). Per run and method the
(time, error) points are sorted by time and each error replaced by the best reached so far (the
lower envelope), because on a loaded machine a larger budget is sometimes timed faster than a smaller
one and `gpm study`'s curves assume times rising with budget. Times to reach an error and crossovers
are then found as in experiments/curves.h (log-log interpolation between points), at the
targets `gpm study` uses (90/50/10% quantiles of all measured errors of the first run).
"""
import csv
import math
import statistics
import sys

METRICS = ["RMSE", "clamped RMSE", "relative MSE", "caustic RMSE"]


def envelope(rows, method, metric):
    pts = sorted((float(r["time s"]), float(r[metric])) for r in rows if r["method"] == method)
    out, best = [], math.inf
    for t, e in pts:
        best = min(best, e)
        out.append((t, best))
    return out


def lerp_log(x, x0, x1, y0, y1):
    u = (math.log(x) - math.log(x0)) / (math.log(x1) - math.log(x0))
    return math.exp(math.log(y0) + u * (math.log(y1) - math.log(y0)))


def time_to_reach(env, target):
    for i, (t, e) in enumerate(env):
        if e > target:
            continue
        if i == 0 or env[i - 1][1] <= target:
            return t
        t0, e0 = env[i - 1]
        return lerp_log(target, e0, e, t0, t)
    return None


def error_at(env, t):
    for (t0, e0), (t1, e1) in zip(env, env[1:]):
        if t0 <= t <= t1:
            return e0 if t1 == t0 else lerp_log(t, t0, t1, e0, e1)
    return env[0][1] if len(env) == 1 and t == env[0][0] else None


def crossovers(a, b):
    out, prev = [], None
    for t in sorted({t for t, _ in a} | {t for t, _ in b}):
        ea, eb = error_at(a, t), error_at(b, t)
        if ea is None or eb is None:
            continue
        d = math.log(ea) - math.log(eb)
        if prev and ((prev[1] > 0 >= d) or (prev[1] < 0 <= d)) and d != prev[1]:
            u = prev[1] / (prev[1] - d)
            out.append((math.exp(math.log(prev[0]) + u * (math.log(t) - math.log(prev[0]))),
                        prev[1] > 0))
        if d != 0:
            prev = (t, d)
    return out


def main(paths):
    runs = [list(csv.DictReader(open(p))) for p in paths]
    methods = list(dict.fromkeys(r["method"] for r in runs[0]))
    fmt = lambda v: f"{v:.3g}" if v is not None else "never"
    for metric in METRICS:
        errors = sorted(float(r[metric]) for r in runs[0])
        targets = [errors[int(q * (len(errors) - 1))] for q in (0.9, 0.5, 0.1)]
        print(f"\n## {metric}\n")
        print(f"| {metric} | " + " | ".join(f"{m} s (per run)" for m in methods) + " | first (per run) |")
        print("|---" * (len(methods) + 2) + "|")
        for target in targets:
            per = [{m: time_to_reach(envelope(rows, m, metric), target) for m in methods}
                   for rows in runs]
            cells = [" / ".join(fmt(p[m]) for p in per) for m in methods]
            firsts = [min(((v, m) for m, v in p.items() if v is not None), default=(0, "-"))[1]
                      for p in per]
            print(f"| {target:.4g} | " + " | ".join(cells) + " | " + " / ".join(firsts) + " |")
        print()
        for k, rows in enumerate(runs, 1):
            envs = {m: envelope(rows, m, metric) for m in methods}
            found = []
            for i, a in enumerate(methods):
                for b in methods[i + 1:]:
                    for t, a_better in crossovers(envs[a], envs[b]):
                        w, l = (a, b) if a_better else (b, a)
                        found.append(f"{w} overtakes {l} at {t:.3g} s")
            print(f"- run {k}: " + ("; ".join(found) if found else "no crossover"))
    print("\n## wall time per render over the runs\n")
    print("| method | budget | min s | median s | max s |\n|---|---|---|---|---|")
    for r in runs[0]:
        key = (r["method"], r["budget"])
        ts = [float(x["time s"]) for rows in runs for x in rows if (x["method"], x["budget"]) == key]
        print(f"| {key[0]} | {key[1]} | {min(ts):.3g} | {statistics.median(ts):.3g} | {max(ts):.3g} |")


if __name__ == "__main__":
    main(sys.argv[1:])
