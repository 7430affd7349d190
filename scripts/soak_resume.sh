#!/usr/bin/env bash
# Soak test of exact resume (not in CI): a training run killed with SIGKILL at random moments
# N times and resumed each time must end with the same metrics.jsonl (timings aside) and the
# same final weights as an uninterrupted run of the same config.
#
#   bash scripts/soak_resume.sh [KILLS] [CONFIG]
#
# KILLS defaults to 10; CONFIG to the small compact-world run of tests/integration/resume.rs
# (20 updates, checkpoint every update). Needs python3 (to compare the metrics).
set -euo pipefail
cd "$(dirname "$0")/.."
kills="${1:-10}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
config="${2:-}"
if [ -z "$config" ]; then
  config="$work/soak.toml"
  # The resume test's run: its TOML is the raw string between r#" and "# in the test file.
  python3 - "$config" <<'PY'
import re, sys
src = open("tests/integration/resume.rs").read()
open(sys.argv[1], "w").write(re.search(r'r#"(.*?)"#', src, re.S).group(1))
PY
fi
cargo build --release --locked -q
avn="$PWD/target/release/avn"
export RAYON_NUM_THREADS="${RAYON_NUM_THREADS:-2}"

"$avn" train --config "$config" --out "$work/straight" > /dev/null 2>&1
"$avn" train --config "$config" --out "$work/killed" > /dev/null 2>&1 &
pid=$!
for i in $(seq "$kills"); do
  sleep "$(python3 -c 'import random; print(round(random.uniform(0.5, 3.0), 2))')"
  if kill -0 "$pid" 2>/dev/null; then
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    echo "kill $i: after $(wc -l < "$work/killed/metrics.jsonl" 2>/dev/null || echo 0) metrics lines"
  fi
  "$avn" train --resume "$work/killed" > /dev/null 2>&1 &
  pid=$!
done
wait "$pid"

python3 - "$work/straight" "$work/killed" <<'PY'
import json, sys
def lines(d):
    out = []
    for l in open(f"{d}/metrics.jsonl"):
        v = json.loads(l)
        for k in ("fps", "env_s", "infer_s", "learn_s"):
            v.pop(k, None)
        out.append(v)
    return out
a, b = lines(sys.argv[1]), lines(sys.argv[2])
bad = [i for i, (x, y) in enumerate(zip(a, b)) if x != y]
if len(a) != len(b) or bad:
    sys.exit(f"metrics differ: {len(a)} vs {len(b)} lines, first differing update {bad[:1]}")
print(f"metrics.jsonl: all {len(a)} lines equal")
PY
last="$(ls "$work/straight" | sed -n 's/^ckpt-\([0-9]*\)\.avnckpt$/\1/p' | sort -n | tail -1)"
"$avn" eval --checkpoint "$work/straight/ckpt-$last.avnckpt" --episodes 20 --json > "$work/a.json"
"$avn" eval --checkpoint "$work/killed/ckpt-$last.avnckpt" --episodes 20 --json > "$work/b.json"
python3 - "$work/a.json" "$work/b.json" <<'PY'
import json, sys
# The records name their checkpoints (different folders); everything else must be equal.
a, b = (json.load(open(p)) for p in sys.argv[1:])
strip = lambda v: {k: x for k, x in v.items() if not (isinstance(x, str) and x.endswith(".avnckpt"))}
if strip(a) != strip(b):
    sys.exit("the final checkpoints evaluate differently")
PY
echo "final checkpoints evaluate identically (20 episodes); soak passed with $kills kills"
