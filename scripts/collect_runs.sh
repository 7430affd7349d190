#!/usr/bin/env bash
# Copies the compact results of finished experiment runs into the repository:
#   docs/experiments/NAME/RUN/   config.toml, metrics.jsonl, test.json, eval-*.json, curves.png
#   pretrained/NAME/RUN/         config.toml and the last checkpoint's weights (`avn weights`:
#                                what `avn eval --checkpoint` and `avn probe` need, a third of
#                                the full checkpoint; the run folder keeps the resumable one)
# A run is finished when every evaluation the experiment asked for has been written (eval-*.json
# beside its test.json); unfinished runs are skipped with a note.
#
#   bash scripts/collect_runs.sh RUNS_DIR NAME [EVALUATIONS]
#
# e.g. bash scripts/collect_runs.sh /path/to/runs/unheard unheard 2
# (AVN names the avn binary; default target/release/avn)
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:?usage: collect_runs.sh RUNS_DIR NAME [EVALUATIONS]}"
name="${2:?usage: collect_runs.sh RUNS_DIR NAME [EVALUATIONS]}"
want="${3:-2}"
avn="${AVN:-target/release/avn}"
[ -x "$avn" ] || { echo "no $avn: build it (cargo build --release) or set AVN" >&2; exit 1; }
for dir in "$runs"/*/; do
  run="$(basename "$dir")"
  evals=$(find "$dir" -maxdepth 1 -name 'eval-*.json' | wc -l)
  if [ ! -f "$dir/test.json" ] || [ "$evals" -lt "$want" ]; then
    echo "skip $run: not finished ($evals of $want evaluations)"
    continue
  fi
  last="$(ls "$dir" | sed -n 's/^ckpt-\([0-9]*\)\.avnckpt$/\1/p' | sort -n | tail -1)"
  mkdir -p "docs/experiments/$name/$run" "pretrained/$name/$run"
  cp "$dir"/config.toml "$dir"/metrics.jsonl "$dir"/curves.png "docs/experiments/$name/$run/"
  # The records name their checkpoints by the path they were evaluated at: made relative
  # (runs/NAME/RUN/...), so that no machine's folder ends up in the repository.
  for f in "$dir"/test.json "$dir"/eval-*.json; do
    sed "s|$(cd "$runs" && pwd)/|runs/$name/|g" "$f" > "docs/experiments/$name/$run/$(basename "$f")"
  done
  cp "$dir/config.toml" "pretrained/$name/$run/"
  "$avn" weights "$dir/ckpt-$last.avnckpt" -o "pretrained/$name/$run/ckpt-$last.avnckpt"
  echo "collected $run (checkpoint $last)"
done
du -sh pretrained 2>/dev/null || true
