#!/usr/bin/env bash
# Retrains the first UPDATES updates (default 12) of a committed run from its config.toml (seed
# and all; the decays' horizon pinned to the run's own length) and checks that every line of
# metrics.jsonl repeats bit for bit, timings aside. Training gives the same bits on every machine
# at one SIMD level (docs/reliability.md), so a mismatch means the code, the SIMD level or the
# machine's libraries changed; the first line that differs is printed.
#   bash scripts/reproduce_check.sh docs/experiments/readme/av_nav_cpu-seed0 [UPDATES]
# Needs a release build (cargo build --release); AVN_SIMD picks the level as usual.
set -euo pipefail
cd "$(dirname "$0")/.."
run=${1:?usage: reproduce_check.sh RUN_DIR [UPDATES]}
updates=${2:-12}
[ -f "$run/config.toml" ] && [ -f "$run/metrics.jsonl" ] || { echo "$run: no config.toml and metrics.jsonl" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
total=$(sed -n 's/^num_updates *= *//p' "$run/config.toml" | head -1)
if grep -q '^decay_updates' "$run/config.toml"; then
  cp "$run/config.toml" "$tmp/config.toml"
else
  sed "/^\[ppo\]/a decay_updates = $total" "$run/config.toml" >"$tmp/config.toml"
fi
./target/release/avn train --config "$tmp/config.toml" --updates "$updates" --out "$tmp/run" --no-tensorboard >/dev/null 2>&1 \
  || { echo "training failed" >&2; ./target/release/avn train --config "$tmp/config.toml" --updates "$updates" --out "$tmp/run2" --no-tensorboard; exit 1; }
python3 - "$run/metrics.jsonl" "$tmp/run/metrics.jsonl" "$updates" <<'PY'
import json, sys
timing = {"env_s", "infer_s", "learn_s", "fps", "eval_s"}
want, got, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
a = [json.loads(l) for l in open(want)][:n]
b = [json.loads(l) for l in open(got)][:n]
if len(a) < n or len(b) < n:
    sys.exit(f"fewer than {n} lines: {len(a)} recorded, {len(b)} retrained")
# Keys one side lacks (a metric added or dropped since the run) are named, not compared.
only = sorted((set(a[0]) ^ set(b[0])) - timing)
for x, y in zip(a, b):
    keys = (set(x) & set(y)) - timing
    diff = {k: (x[k], y[k]) for k in sorted(keys) if x[k] != y[k]}
    if diff:
        sys.exit(f"update {x.get('update')}: recorded vs retrained {diff}")
print(f"{n} of {n} metrics lines repeat bit for bit (timings aside)"
      + (f"; not compared, in one side only: {', '.join(only)}" if only else ""))
PY
