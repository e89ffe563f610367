#!/usr/bin/env python3
"""The count error the simulated detector leaves even to a perfect tracker and sizer.

Each observable fruit (the simulator's rule: at least 30 % of it visible in at least 4 frames,
detected or not) is counted here from the detector's masks alone, as the visibility rule would
count it with the true disc and perfect tracking: a fruit counts when at least 4 of its
single-fruit masks cover `--fraction` of its true disc (`area_px / full_px`), or, in the second
line, when their true visible share does (`visible_px / full_px`: no mask noise, only the
detector's misses and merges). With `--merged`, a mask the detector merged over several fruit
counts for each of them with the merged mask's share (what a perfect split of merged masks
would give, as an upper bound). Needs the `session_<k>_<date>_detections.csv` tables that
`orchard-sim` writes.

  tests/bench/detector_floor.py SIM_DIR [--fraction 0.3] [--frames 4] [--merged]
"""
import argparse
import collections
import csv
import glob
import json
import os


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sim", help="orchard-sim output directory")
    parser.add_argument("--fraction", type=float, default=0.3)
    parser.add_argument("--frames", type=int, default=4)
    parser.add_argument("--merged", action="store_true",
                        help="count merged masks for each of their fruit")
    args = parser.parse_args()
    truth = json.load(open(os.path.join(args.sim, "ground_truth.json")))
    print("SESSION  DATE        OBSERVABLE  MASKS FROM         MISSED  EXTRA  ERROR")
    for k, session in enumerate(truth["sessions"]):
        tables = glob.glob(os.path.join(args.sim, f"session_{k}_{session['date']}_detections.csv"))
        if not tables:
            print(f"S{k + 1}       {session['date']}  no detection table")
            continue
        shares = collections.defaultdict(list)
        for row in csv.DictReader(open(tables[0])):
            fruits = row["fruits"].split(";")
            full = int(row["full_px"])
            fruits = [f for f in fruits if f and f != "-"]
            if not fruits or full <= 0 or (len(fruits) > 1 and not args.merged):
                continue
            for fruit in fruits:
                shares[fruit].append((int(row["area_px"]) / full, int(row["visible_px"]) / full))
        observable = {f["id"] for f in session["fruits"] if f["observable"]}
        for name, index in (("detected area", 0), ("true visible", 1)):
            counted = {f for f, s in shares.items()
                       if sum(1 for x in s if x[index] >= args.fraction) >= args.frames}
            missed = len(observable - counted)
            extra = len(counted - observable)
            error = 100.0 * (extra - missed) / max(1, len(observable))
            print(f"S{k + 1:<7d} {session['date']}  {len(observable):10d}  {name:17s}  "
                  f"{missed:6d}  {extra:5d}  {error:+.1f} %")


if __name__ == "__main__":
    main()
