#!/usr/bin/env python3
"""Which true fruit each counted fruit's masks belong to, from the simulator's detection table.

Usage: track_purity.py SIM_DIR ORCHARD_DB [--list] [--dropped] [--duplicates]

SIM_DIR holds orchard-sim's ground_truth.json and session_<k>_<date>_detections.csv (one row per
mask of /fruit_masks with the fruit ids it covers); ORCHARD_DB is the SQLite file of an orchardd
that localized those sessions (`KEEP=DIR KEEP_DB=1 tests/bench/localize_eval.sh`). Each stored
observation is matched to the detection of the same image stamp whose pixel mean lies within
0.5 px of its (u, v). Then, per session:
- a counted fruit is *pure* when all its matched masks show one true fruit, *mixed* otherwise;
  its true fruit is the one most of its masks show;
- an observable true fruit is *found* (one counted fruit is its), *duplicated* (more than one),
  *absorbed* (its masks are in counted fruits, all of them another fruit's), or *dropped* (none of
  its masks is in a counted fruit: the count rules removed its tracks, or it was never detected).
With --dropped, for the dropped fruit that were detected: how many of their single-fruit masks
cover 30 % of the true disc (area_px / full_px), how many the true visible pixels do
(visible_px / full_px), and their true diameter against the session's diameter floor of the
visibility rule (0.8 x the median stored diameter).
With --duplicates, for each pair of counted fruit that show one true fruit most: whether they
share frames and whether both are pure, and how many duplicated fruit have a mask that the
detector merged with a neighbour's (a mask of several fruit), so that the tracker's mixing can
be told from the detector's.
"""
import collections
import csv
import glob
import json
import os
import sqlite3
import sys


def load_detections(path):
    by_stamp = collections.defaultdict(list)
    single = collections.defaultdict(list)  # fruit -> (area_px, visible_px, full_px)
    with open(path) as f:
        for row in csv.DictReader(f):
            fruits = [x for x in row['fruits'].split(';') if x]
            by_stamp[round(float(row['stamp']), 3)].append(
                (float(row['u']), float(row['v']), fruits))
            if len(fruits) == 1 and 'full_px' in row:
                single[fruits[0]].append(
                    (int(row['area_px']), int(row['visible_px']), int(row['full_px'])))
    return by_stamp, single


def match(by_stamp, stamp, u, v):
    best = None
    for du in (0.0, -0.001, 0.001):
        for d in by_stamp.get(round(stamp + du, 3), []):
            e = (d[0] - u) ** 2 + (d[1] - v) ** 2
            if e <= 0.25 and (best is None or e < best[0]):
                best = (e, d[2])
    return None if best is None else best[1]


def session_report(truth_session, detections_path, db, listing, dropped_detail,
                   duplicates_detail):
    by_stamp, single = load_detections(detections_path)
    row = db.execute("select id from sessions where date=? order by id desc",
                     (truth_session['date'],)).fetchone()
    if row is None:
        return None
    sid = row[0]
    observable = {f['id'] for f in truth_session['fruits'] if f['observable']}
    detected = collections.Counter()
    for masks in by_stamp.values():
        for _, _, fruits in masks:
            for fid in fruits:
                detected[fid] += 1
    owners = collections.defaultdict(collections.Counter)  # true fruit -> counted fruit -> masks
    stats = collections.Counter()
    counted = {}  # counted fruit -> (frames, pure, has a mask of several fruit)
    for (fid,) in db.execute("select id from fruits where session_id=?", (sid,)).fetchall():
        shows = collections.Counter()
        frames = set()
        merged_mask = False
        for stamp, u, v, frame in db.execute(
                "select stamp, u, v, frame from observations where fruit_id=?", (fid,)):
            frames.add(frame)
            fruits = match(by_stamp, stamp, u, v)
            stats['observations'] += 1
            if fruits is None:
                stats['unmatched observations'] += 1
                continue
            if not fruits:
                shows['false positive'] += 1
            merged_mask |= len(fruits) > 1
            for t in fruits:
                shows[t] += 1
        counted[fid] = (frames, len(shows) == 1, merged_mask)
        stats['counted'] += 1
        real = {t: n for t, n in shows.items() if t != 'false positive'}
        if not real:
            stats['counted: false positives only'] += 1
            continue
        stats['counted: pure' if len(shows) == 1 else 'counted: mixed'] += 1
        main = max(real, key=lambda t: (real[t], t))
        owners[main][fid] += real[main]
        for t, n in real.items():
            if t != main:
                owners[t][('other', fid)] += n
    fate = collections.Counter()
    dropped = []
    for t in observable:
        own = [k for k in owners.get(t, {}) if not isinstance(k, tuple)]
        other = [k for k in owners.get(t, {}) if isinstance(k, tuple)]
        kind = ('found' if len(own) == 1 else 'duplicated' if own else
                'absorbed' if other else 'dropped (detected)' if detected[t] else
                'dropped (never detected)')
        fate[kind] += 1
        if listing and kind != 'found':
            print(f"  {truth_session['date']} {t} {kind}: masks {detected[t]}, "
                  f"counted fruits {len(own)}, in others {len(other)}")
        if dropped_detail and kind == 'dropped (detected)':
            dropped.append(t)
    if dropped_detail:
        report_dropped(truth_session, dropped, single, db, sid)
    if duplicates_detail:
        report_duplicates(owners, counted)
    return stats, fate, len(observable)


def report_duplicates(owners, counted):
    pairs = collections.Counter()
    fruit = collections.Counter()
    for t, own in owners.items():
        ids = [k for k in own if not isinstance(k, tuple)]
        if len(ids) < 2:
            continue
        fruit['with a mask of several fruit' if any(counted[i][2] for i in ids) else
              'without a mask of several fruit'] += 1
        for i in range(len(ids)):
            for j in range(i + 1, len(ids)):
                a, b = counted[ids[i]], counted[ids[j]]
                pairs[('sharing frames' if a[0] & b[0] else 'disjoint frames',
                       'both pure' if a[1] and b[1] else 'mixed')] += 1
    print(f"   duplicated fruit: {', '.join(f'{v} {k}' for k, v in sorted(fruit.items()))}")
    for key, n in sorted(pairs.items()):
        print(f"     {n:4d} pairs  {'; '.join(key)}")


def report_dropped(truth_session, dropped, single, db, sid):
    diameters = sorted(d for (d,) in db.execute(
        "select diameter_m from fruits where session_id=? and diameter_m is not null", (sid,)))
    floor = 0.8 * diameters[len(diameters) // 2] if diameters else 0.0
    true_d = {f['id']: f['diameter_m'] for f in truth_session['fruits']}
    bins = collections.Counter()
    for t in dropped:
        masks = single.get(t, [])
        by_mask = sum(1 for a, v, full in masks if full > 0 and a >= 0.3 * full)
        by_truth = sum(1 for a, v, full in masks if full > 0 and v >= 0.3 * full)
        bins[('masks cover 30 % of the true disc in >= 4' if by_mask >= 4 else
              'masks cover it in < 4',
              'true visible >= 30 % in >= 4' if by_truth >= 4 else 'true visible in < 4',
              'true diameter under the floor' if true_d[t] < floor else 'true diameter >= floor')] += 1
    print(f"   dropped, detected: {len(dropped)}; floor {100 * floor:.1f} cm")
    for key, n in sorted(bins.items()):
        print(f"     {n:4d}  {'; '.join(key)}")


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    sim, db_path = sys.argv[1], sys.argv[2]
    listing = '--list' in sys.argv[3:]
    dropped_detail = '--dropped' in sys.argv[3:]
    duplicates_detail = '--duplicates' in sys.argv[3:]
    truth = json.load(open(os.path.join(sim, 'ground_truth.json')))
    db = sqlite3.connect(db_path)
    for k, session in enumerate(truth['sessions']):
        paths = glob.glob(os.path.join(sim, f"session_{k}_{session['date']}_detections.csv"))
        if not paths:
            print(f"S{k + 1} {session['date']}: no detection table (simulated before it existed)")
            continue
        report = session_report(session, paths[0], db, listing, dropped_detail,
                                duplicates_detail)
        if report is None:
            print(f"S{k + 1} {session['date']}: not in the database")
            continue
        stats, fate, observable = report
        print(f"S{k + 1} {session['date']}: observable {observable}; " +
              ', '.join(f'{k} {v}' for k, v in sorted(fate.items())))
        print('   ' + ', '.join(f'{k} {v}' for k, v in sorted(stats.items())))


if __name__ == '__main__':
    main()
