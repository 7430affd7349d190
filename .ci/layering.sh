#!/usr/bin/env bash
# The crate graph of ARCHITECTURE.md, checked on the real dependency tree (normal edges only).
set -euo pipefail
fail=0
deps() { cargo tree --locked -p "$1" -e normal --prefix none --format '{p}' | awk '{print $1}' | sort -u; }

for c in avn-core avn-acoustics avn-augment avn-env; do
  if deps "$c" | grep -E '^(burn|burn-[a-z-]+|cubecl.*)$' >/dev/null; then
    echo "layering: $c must not depend on burn:"; deps "$c" | grep -E '^(burn|cubecl)'; fail=1
  fi
done

# Forbidden edges: "crate:dependency".
for edge in \
  avn-core:avn-acoustics avn-core:avn-augment avn-core:avn-env avn-core:avn-models \
  avn-acoustics:avn-augment avn-acoustics:avn-env avn-acoustics:avn-models \
  avn-augment:avn-env avn-env:avn-augment \
  avn-models:avn-env avn-models:avn-acoustics avn-models:avn-augment \
  avn-rl:avn-contrastive avn-contrastive:avn-rl avn-contrastive:avn-env \
  avn-core:avn avn-acoustics:avn avn-augment:avn avn-env:avn avn-models:avn avn-contrastive:avn avn-rl:avn; do
  crate=${edge%%:*}; dep=${edge##*:}
  if deps "$crate" | grep -qx "$dep"; then
    echo "layering: $crate must not depend on $dep"; fail=1
  fi
done

# The default build is flex only: no GPU backend unless the `wgpu` or `cuda` feature asks
# (burn-tensor's small cubecl-common, -environment and -zspace are always there).
if deps avn | grep -E '^(wgpu|wgpu-[a-z-]+|naga|cubecl-wgpu|cubecl-cuda|cubecl-runtime|cudarc|burn-wgpu|burn-cuda|burn-cubecl)$' >/dev/null; then
  echo "layering: the default build of avn pulls a GPU backend:"; deps avn | grep -E '^(wgpu|naga|cubecl-wgpu|cubecl-cuda|cubecl-runtime|cudarc|burn-wgpu|burn-cuda|burn-cubecl)'; fail=1
fi

# burn enters at avn-models, exactly as pinned.
if ! deps avn-models | grep -qx burn; then echo "layering: avn-models should depend on burn"; fail=1; fi
# The Python bindings (a workspace of their own) sit on the simulator crates only: no burn, no
# learner, no facade.
if cargo tree --locked --manifest-path bindings/python/Cargo.toml -e normal --prefix none --format '{p}' \
    | awk '{print $1}' | grep -E '^(burn|burn-[a-z-]+|avn-models|avn-rl|avn-contrastive|avn)$' >/dev/null; then
  echo "layering: avn-python must depend on avn-core, avn-acoustics, avn-augment and avn-env only"; fail=1
fi
[ "$fail" = 0 ] && echo "layering ok"
exit "$fail"
