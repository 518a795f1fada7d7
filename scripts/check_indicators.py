"""pymoo's HV and IGDPlus against this project's hypervolume and IGD+.

Usage: check_indicators.py CASES.json RESULTS.json (see check_indicators.sh).
CASES holds point sets (raw objectives, all minimised), each with its
problem's hypervolume reference point and sampled true front, and pymoo runs
(directories written by scripts/pymoo_nsga2.py); RESULTS this project's
values on them. Every value is recomputed with pymoo.indicators.hv.HV
(ref_point, no normalisation) and pymoo.indicators.igd_plus.IGDPlus (the
true front, no normalisation) and compared to 1e-9 (absolute, relative above
1). Prints "ok <indicator> ..." per indicator, every mismatch, and exits 1 if
there is one.
"""

import csv
import json
import math
import os
import sys

import numpy as np
import pymoo
from pymoo.indicators.hv import HV
from pymoo.indicators.igd_plus import IGDPlus

TOLERANCE = 1e-9
failures = []
worst = {}
counts = {}


def check(group, where, ours, reference):
    if ours is None or reference is None or math.isnan(ours) or math.isnan(reference):
        ok, diff = False, math.inf
    else:
        diff = abs(ours - reference) / max(1.0, abs(reference))
        ok = diff <= TOLERANCE
    worst[group] = max(worst.get(group, 0.0), diff)
    counts[group] = counts.get(group, 0) + 1
    if not ok:
        failures.append(f"{group} {where}: ours {ours!r}, pymoo {reference!r}")


def objectives(path, names):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r[n]) for n in names] for r in rows])


def main(argv):
    if len(argv) != 3:
        print("usage: check_indicators.py CASES.json RESULTS.json", file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        cases = json.load(f)
    with open(argv[2]) as f:
        results = json.load(f)
    for case, ours in zip(cases["sets"], results["sets"], strict=True):
        points = np.array(case["points"], dtype=float)
        ref = np.array(case["reference"], dtype=float)
        front = np.array(case["true_front"], dtype=float)
        where = case["name"]
        group = f"{len(ref)}-D"
        check(f"hv {group}", where, ours["hypervolume"], float(HV(ref_point=ref)(points)))
        check(f"igd_plus {group}", where, ours["igd_plus"], float(IGDPlus(front)(points)))
    for case, ours in zip(cases["runs"], results["runs"], strict=True):
        names = case["objectives"]
        ref = np.array(case["reference"], dtype=float)
        front = np.array(case["true_front"], dtype=float)
        where = os.path.basename(case["dir"])
        group = f"{case['task']} run"
        every = objectives(os.path.join(case["dir"], "evaluations.csv"), names)
        final = objectives(os.path.join(case["dir"], "population.csv"), names)
        check(f"hv {group}", f"{where} evaluations", ours["hypervolume"],
              float(HV(ref_point=ref)(every)))
        check(f"igd_plus {group}", f"{where} evaluations", ours["igd_plus"],
              float(IGDPlus(front)(every)))
        check(f"hv {group}", f"{where} final population", ours["population_hypervolume"],
              float(HV(ref_point=ref)(final)))
        check(f"igd_plus {group}", f"{where} final population", ours["population_igd_plus"],
              float(IGDPlus(front)(final)))
    print(f"pymoo {pymoo.__version__}")
    for group in sorted(worst):
        print(f"ok {group}: {counts[group]} values, largest difference {worst[group]:.2e}"
              if not any(x.startswith(group + " ") for x in failures)
              else f"FAILED {group}: largest difference {worst[group]:.2e}")
    for failure in failures:
        print(failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
