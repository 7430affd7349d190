#!/usr/bin/env bash
# avn's fuzzing campaign (docs/reliability.md): seeds each target's corpus from the repository's
# own files and, where AVN_TESTDATA points at the shared test data, from the SoundSpaces fixture;
# then runs each target for SECONDS (default 300) on one core and prints libFuzzer's final
# statistics (executions, coverage). Needs the nightly toolchain; installs cargo-fuzz if missing.
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]
# Targets: wav graph_pickle episodes points checkpoint run_config experiment_spec eval_record.
# A crash leaves its input in
# fuzz/artifacts/TARGET/; reproduce it with `cargo +nightly fuzz run -s none -O TARGET FILE`.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-300}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(wav graph_pickle episodes points checkpoint run_config experiment_spec eval_record)
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked

corpus=fuzz/corpus
mkdir -p "$corpus"/{wav,graph_pickle,episodes,points,checkpoint,run_config,experiment_spec,eval_record}
cp configs/*.toml "$corpus/run_config/"
cp configs/experiments/*.toml "$corpus/experiment_spec/"
# Small evaluation records (the README runs' tests).
for f in docs/experiments/readme/*/test.json; do cp "$f" "$corpus/eval_record/$(basename "$(dirname "$f")").json"; done
# Two small WAVs: 16-bit mono and 32-bit float stereo.
python3 - "$corpus/wav" <<'PY'
import math, struct, sys, wave
out = sys.argv[1]
with wave.open(f"{out}/mono16.wav", "wb") as w:
    w.setnchannels(1); w.setsampwidth(2); w.setframerate(16000)
    w.writeframes(b"".join(struct.pack("<h", int(8000 * math.sin(i / 5))) for i in range(64)))
data = b"".join(struct.pack("<ff", math.sin(i / 7), math.cos(i / 7)) for i in range(32))
fmt = struct.pack("<HHIIHH", 3, 2, 16000, 16000 * 8, 8, 32)
body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) + data
open(f"{out}/stereo_f32.wav", "wb").write(b"RIFF" + struct.pack("<I", len(body)) + body)
PY
if [ -n "${AVN_TESTDATA:-}" ] && [ -d "$AVN_TESTDATA/soundspaces" ]; then
  ss="$AVN_TESTDATA/soundspaces"
  cp "$ss"/metadata/mp3d/*/graph.pkl "$corpus/graph_pickle/" 2>/dev/null || true
  cp "$ss"/metadata/mp3d/*/points.txt "$corpus/points/" 2>/dev/null || true
  for gz in $(find "$ss/datasets" -name '*.json.gz' | head -2); do
    name=$(basename "$gz" .json.gz)
    { printf '\x00'; cat "$gz"; } > "$corpus/episodes/$name.raw"
    { printf '\x01'; gzip -dc "$gz"; } > "$corpus/episodes/$name.json"
  done
  rir=$(find "$ss/binaural_rirs" -name '*.wav' | head -1)
  [ -n "$rir" ] && cp "$rir" "$corpus/wav/rir.wav"
fi

# Build once, then run the binaries directly (a later edit of the tree does not rebuild them
# mid-campaign). A crash stops that target only (libFuzzer exits at its first crash).
(cd fuzz && cargo +nightly fuzz build -s none -O)
bin=fuzz/target/x86_64-unknown-linux-gnu/release
for t in "${targets[@]}"; do
  echo "=== $t: ${secs} s"
  mkdir -p "fuzz/artifacts/$t"
  if "$bin/$t" -artifact_prefix="fuzz/artifacts/$t/" -max_total_time="$secs" -max_len=65536 \
      -rss_limit_mb=4096 -print_final_stats=1 "$corpus/$t" > "fuzz/last-$t.log" 2>&1; then
    status=ok
  else
    status="CRASH (input in fuzz/artifacts/$t/)"
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb|^#[0-9]+.*DONE|panicked|SUMMARY" \
    "fuzz/last-$t.log" | tail -6 || true
  echo "$t: $status"
done
