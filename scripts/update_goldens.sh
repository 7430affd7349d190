#!/usr/bin/env bash
# Writes tests/goldens/fingerprints.txt again: the training fingerprints (examples/fingerprints.rs)
# at every SIMD level this CPU has, keeping the lines of levels it lacks (v4 on a CPU without
# AVX-512). Run it after a change that means to move training's bits, and say why in the commit.
#   bash scripts/update_goldens.sh
set -euo pipefail
cd "$(dirname "$0")/.."
file=tests/goldens/fingerprints.txt
cargo build --workspace --release --locked --all-targets
tmp=$(mktemp)
err=$(mktemp)
{
  echo "# Training fingerprints per SIMD level (examples/fingerprints.rs, written by"
  echo "# scripts/update_goldens.sh); tests/integration/goldens.rs checks them."
} >"$tmp"
for level in scalar v3 v4; do
  if lines=$(AVN_SIMD=$level ./target/release/examples/fingerprints 2>"$err") \
      && ! grep -q "cannot run" "$err"; then
    echo "$lines" >>"$tmp"
    echo "$level: recorded on $(lscpu | sed -n 's/^Model name: *//p')"
  elif [ -f "$file" ] && grep -q "^$level " "$file"; then
    grep "^$level " "$file" >>"$tmp"
    echo "$level: this CPU lacks it; its lines kept"
  else
    echo "$level: this CPU lacks it; no lines"
  fi
done
rm -f "$err"
mv "$tmp" "$file"
