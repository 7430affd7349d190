#!/usr/bin/env python3
"""The AV-WaN pilots' table (issue 33): per run, the means of the last 25 updates' training
diagnostics (metrics.jsonl) and the argmax test (test.json); per pilot, the mean over its seeds.

    python3 scripts/pilots_table.py docs/experiments/av_wan_pilots/*-seed*

Columns: waypoints trained on; entropy (nats; uniform over 81 cells is 4.39); the angle between
the chosen waypoint and the true direction to the goal (degrees; a blind choice averages 90);
shares of waypoints that repeat the previous one, stall (end with no progress), lie outside
free space and are STOP; training success and SPL (sampled actions, the last 50 episodes);
the value function's explained variance; the test's success and SPL (argmax, as AV-WaN
evaluates). Standard library only.
"""

import json
import os
import sys
from collections import defaultdict

LAST = 25
KEYS = [
    ("entropy", "entropy", 2),
    ("angle°", "wp_goal_angle", 1),
    ("repeat", "wp_repeated", 3),
    ("stall", "wp_stalled", 3),
    ("outside", "wp_outside", 3),
    ("STOP", "wp_stop", 3),
    ("train SR", "success", 3),
    ("train SPL", "spl", 3),
    ("expl. var.", "explained_variance", 2),
]


def run_row(d):
    lines = [json.loads(l) for l in open(os.path.join(d, "metrics.jsonl")) if l.strip()]
    tail = lines[-LAST:]
    row = {"waypoints": lines[-1]["frames"]}
    for _, k, _ in KEYS:
        vals = [x[k] for x in tail if isinstance(x.get(k), (int, float))]
        row[k] = sum(vals) / len(vals) if vals else float("nan")
    test = os.path.join(d, "test.json")
    if os.path.exists(test):
        r = json.load(open(test))["results"]
        row["test SR"] = r["success"]["mean"]
        row["test SPL"] = r["spl"]["mean"]
    else:
        row["test SR"] = row["test SPL"] = float("nan")
    return row


def fmt(v, digits):
    return "—" if v != v else f"{v:.{digits}f}"


def main(dirs):
    cols = [("waypoints", "waypoints", 0)] + KEYS + [("test SR", "test SR", 3), ("test SPL", "test SPL", 3)]
    print("| run | " + " | ".join(c[0] for c in cols) + " |")
    print("|---" * (len(cols) + 1) + "|")
    by_pilot = defaultdict(list)
    for d in sorted(dirs):
        if not os.path.exists(os.path.join(d, "metrics.jsonl")):
            continue
        name = os.path.basename(d.rstrip("/"))
        row = run_row(d)
        by_pilot[name.rsplit("-seed", 1)[0]].append(row)
        print(f"| {name} | " + " | ".join(fmt(row[k], n) for _, k, n in cols) + " |")
    print()
    print("| pilot (mean over seeds) | seeds | " + " | ".join(c[0] for c in cols) + " |")
    print("|---" * (len(cols) + 2) + "|")
    for pilot, rows in by_pilot.items():
        mean = {k: sum(r[k] for r in rows) / len(rows) for _, k, _ in cols}
        print(f"| {pilot} | {len(rows)} | " + " | ".join(fmt(mean[k], n) for _, k, n in cols) + " |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
