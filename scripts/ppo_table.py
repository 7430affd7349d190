"""The table of examples/python/ppo_minimal.py's runs: per seed, and over seeds the mean, the
range and a seed-level t interval (t over the per-seed means, 95 %) of the trained agent's test
success and SPL minus the random agent's on the same episodes.

    python3 scripts/ppo_table.py docs/experiments/python_ppo/seed*/result.json
"""

import json
import math
import statistics
import sys

# Student's t, 0.975 quantile, by degrees of freedom (1-10).
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228]


def main():
    rows = [json.load(open(p)) for p in sys.argv[1:]]
    rows.sort(key=lambda r: r["seed"])
    # ± is the normal-approximation 95 % half-width over the seed's episodes (result.json).
    print("| seed | frames | minutes | success (200 ep.) | SPL | random success | random SPL |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        t, z = r["trained"], r["random"]
        print(f"| {r['seed']} | {r['frames']} | {r['training_minutes']:.1f} | "
              f"{t['success']:.3f} ± {t['success_ci95']:.3f} | {t['spl']:.3f} ± {t['spl_ci95']:.3f} | "
              f"{z['success']:.3f} | {z['spl']:.3f} |")
    for key in ("success", "spl"):
        diff = [r["trained"][key] - r["random"][key] for r in rows]
        n = len(diff)
        mean = statistics.fmean(diff)
        half = T975[n - 2] * statistics.stdev(diff) / math.sqrt(n) if n > 1 else float("nan")
        print(f"\n{key}, trained - random over {n} seeds: mean {mean:.3f}, range "
              f"{min(diff):.3f}-{max(diff):.3f}, seed-level t 95 % [{mean - half:.3f}, {mean + half:.3f}]")


if __name__ == "__main__":
    main()
