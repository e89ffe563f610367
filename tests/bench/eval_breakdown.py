#!/usr/bin/env python3
"""Where a session's estimates go wrong, against simulator ground truth.

  tests/bench/eval_breakdown.py TRUTH EXPORT SESSION_INDEX

TRUTH is orchard-sim's ground_truth.json, EXPORT `orchard export --format json` (KEEP=DIR of
localize_eval.sh keeps it). The session's estimates are put in the world frame with
world_from_odom and aligned to the true fruits (yaw and shift, nearest neighbours within 30,
20 then 10 cm), then matched one to one within 10 cm, nearest pairs first; `orchard eval` does
the same with a full rigid fit and an optimal assignment; the counts agree within about 1 % of
the fruits (held-out 07-19: 203 missed here, 201 there; tuning 07-19: 290 and 279). Prints:
  - misses and hits of the observable fruits by frames_detectable, frames_visible, diameter
    and best_visible_fraction, and by 5 m bins along the rows (x);
  - unmatched estimates by their distance to the nearest true fruit (10-30 cm: displaced);
  - misses per row and side (each side is one pass of the walk);
  - per row, side and 5 m bin: estimates, displaced ones, and the median residual (estimate
    minus nearest true fruit) in cm: a bent or doubled map shows as a residual that runs
    along the row.
Standard library only.
"""
import collections
import json
import math
import sys

CELL = 0.3


def grid(points):
    cells = collections.defaultdict(list)
    for i, p in enumerate(points):
        cells[(math.floor(p[0] / CELL), math.floor(p[1] / CELL))].append(i)
    return cells


def nearest(cells, points, q):
    cx, cy = math.floor(q[0] / CELL), math.floor(q[1] / CELL)
    best = (math.inf, -1)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for i in cells.get((cx + dx, cy + dy), ()):
                d = math.dist(points[i], q)
                if d < best[0]:
                    best = (d, i)
    return best


def align(estimates, truths, truth_cells):
    for gate in (0.3, 0.2, 0.1, 0.1, 0.1):
        pairs = [(p, truths[i]) for p in estimates
                 for d, i in [nearest(truth_cells, truths, p)] if d < gate]
        if len(pairs) < 10:
            break
        n = len(pairs)
        me = [sum(a[j] for a, _ in pairs) / n for j in range(3)]
        mt = [sum(b[j] for _, b in pairs) / n for j in range(3)]
        sxx = sum((a[0] - me[0]) * (b[0] - mt[0]) + (a[1] - me[1]) * (b[1] - mt[1])
                  for a, b in pairs)
        sxy = sum((a[0] - me[0]) * (b[1] - mt[1]) - (a[1] - me[1]) * (b[0] - mt[0])
                  for a, b in pairs)
        c, s = math.cos(math.atan2(sxy, sxx)), math.sin(math.atan2(sxy, sxx))
        estimates = [[c * (p[0] - me[0]) - s * (p[1] - me[1]) + mt[0],
                      s * (p[0] - me[0]) + c * (p[1] - me[1]) + mt[1],
                      p[2] - me[2] + mt[2]] for p in estimates]
    return estimates


def match(estimates, truths, truth_cells, gate=0.1):
    candidates = []
    for e, p in enumerate(estimates):
        cx, cy = math.floor(p[0] / CELL), math.floor(p[1] / CELL)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for t in truth_cells.get((cx + dx, cy + dy), ()):
                    d = math.dist(p, truths[t])
                    if d < gate:
                        candidates.append((d, t, e))
    candidates.sort()
    truth_of, estimate_of = {}, {}
    for _, t, e in candidates:
        if t not in estimate_of and e not in truth_of:
            estimate_of[t], truth_of[e] = e, t
    return truth_of, estimate_of


def histogram(fruits, ids, key, edges):
    counts = [0] * (len(edges) + 1)
    for i in ids:
        counts[sum(fruits[i][key] >= e for e in edges)] += 1
    return counts


def median(values):
    return sorted(values)[len(values) // 2]


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    truth = json.load(open(sys.argv[1]))
    export = json.load(open(sys.argv[2]))
    k = int(sys.argv[3])
    ts = truth['sessions'][k]
    es = next((s for s in export['sessions'] if s.get('date') == ts['date']), None)
    if es is None:
        sys.exit(f"the export has no session dated {ts['date']}")
    w = ts['world_from_odom']
    estimates = [[sum(w[r][c] * f['position'][c] for c in range(3)) + w[r][3] for r in range(3)]
                 for f in es['fruits']]
    fruits = ts['fruits']
    truths = [f['position'] for f in fruits]
    truth_cells = grid(truths)
    estimates = align(estimates, truths, truth_cells)
    truth_of, estimate_of = match(estimates, truths, truth_cells)

    observable = [i for i, f in enumerate(fruits) if f['observable']]
    missed = [i for i in observable if i not in estimate_of]
    hit = [i for i in observable if i in estimate_of]
    print(f"session {k} {ts['date']}: {len(estimates)} estimates, {len(observable)} observable, "
          f"{len(hit)} matched, {len(missed)} missed, "
          f"{len(estimates) - len(truth_of)} unmatched estimates")
    for key, edges in (('frames_detectable', [2, 4, 6, 8, 12, 20]),
                       ('frames_visible', [4, 8, 12, 20, 40]),
                       ('diameter_m', [0.02, 0.03, 0.04, 0.05, 0.06, 0.07]),
                       ('best_visible_fraction', [0.3, 0.5, 0.7, 0.9])):
        m, h = histogram(fruits, missed, key, edges), histogram(fruits, hit, key, edges)
        share = [round(100 * a / (a + b)) if a + b else 0 for a, b in zip(m, h)]
        print(f"  {key} (bins from {edges}): missed {m}, matched {h}, missed % {share}")
    by_x = collections.Counter(5 * math.floor(fruits[i]['position'][0] / 5) for i in observable)
    missed_x = collections.Counter(5 * math.floor(fruits[i]['position'][0] / 5) for i in missed)
    print("  missed by 5 m along x: " +
          ", ".join(f"{x}: {missed_x[x]}/{by_x[x]}" for x in sorted(by_x)))
    unmatched = [nearest(truth_cells, truths, estimates[e])[0]
                 for e in range(len(estimates)) if e not in truth_of]
    print(f"  unmatched estimates by distance to the nearest true fruit: "
          f"<10 cm {sum(d < 0.1 for d in unmatched)}, "
          f"10-30 cm {sum(0.1 <= d < 0.3 for d in unmatched)}, >=30 cm {sum(d >= 0.3 for d in unmatched)}")

    rows = collections.defaultdict(list)
    for t in truth['trees']:
        rows[t['row']].append(t['position'][1])
    row_y = {r: sum(v) / len(v) for r, v in rows.items()}
    def side_of(t):
        row = min(row_y, key=lambda r: abs(row_y[r] - t[1]))
        return row, '+' if t[1] > row_y[row] else '-'
    by_side = collections.Counter(side_of(fruits[i]['position']) for i in observable)
    missed_side = collections.Counter(side_of(fruits[i]['position']) for i in missed)
    print("  missed by row and side (of the true fruit): " +
          ", ".join(f"{r} {s}: {missed_side[(r, s)]}/{by_side[(r, s)]}" for r, s in sorted(by_side)))
    bins = collections.defaultdict(list)
    for p in estimates:
        d, i = nearest(truth_cells, truths, p)
        if d >= 0.3:
            continue
        t = truths[i]
        row = min(row_y, key=lambda r: abs(row_y[r] - t[1]))
        side = '+' if p[1] > row_y[row] else '-'
        bins[(row, side, 5 * math.floor(t[0] / 5))].append((d, p[0] - t[0], p[1] - t[1], p[2] - t[2]))
    print("  row side x-bin  estimates  displaced(10-30 cm)  median dx dy dz (cm)")
    for (row, side, x), v in sorted(bins.items()):
        far = sum(d >= 0.1 for d, *_ in v)
        dx, dy, dz = (100 * median([r[j] for r in v]) for j in (1, 2, 3))
        print(f"  {row} {side} {x:4d}..{x + 5:<4d} {len(v):5d} {far:5d}   {dx:+6.1f} {dy:+6.1f} {dz:+6.1f}")


if __name__ == '__main__':
    main()
