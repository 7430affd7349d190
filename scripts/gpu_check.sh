#!/usr/bin/env bash
# burn's GPU backends checked against flex, on this machine's Vulkan device: Mesa's lavapipe
# (Vulkan on the CPU, installed when missing) unless AVN_TEST_DEVICE names another
# (`wgpu`, `wgpu:N`, `cuda:N`). Not part of .ci/run: it compiles burn's wgpu backend and the
# test binary a second time (about 15 minutes on 2 cores). docs/scale.md says what it checks.
#
#   bash scripts/gpu_check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export AVN_TEST_DEVICE="${AVN_TEST_DEVICE:-wgpu:cpu}"
if [ "$AVN_TEST_DEVICE" = wgpu:cpu ] && ! ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1; then
  if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers >/dev/null
  else
    echo "gpu_check: lavapipe (Debian: mesa-vulkan-drivers) is needed for wgpu:cpu" >&2; exit 1
  fi
fi
# Mesa and wgpu want a runtime directory; a batch shell may have none.
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "$XDG_RUNTIME_DIR" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d)"; export XDG_RUNTIME_DIR
fi

echo "=== agreement with flex on $AVN_TEST_DEVICE"
cargo test --release --locked --features wgpu --test integration -- wgpu --nocapture --test-threads 1

echo "=== avn bench train on $AVN_TEST_DEVICE (on lavapipe a check that it runs, not a speed)"
cargo run --release --locked --features wgpu -q -- bench train --device "$AVN_TEST_DEVICE" --repeats 1

echo "=== cargo check --features cuda"
# cubecl-cuda 0.11's build downloads a prebuilt LLVM bundle (tracel-llvm-bundler) from the
# network; DOCS_RS skips that download (as on docs.rs), so that avn's code against the CUDA
# backend type-checks on a machine without that network or a CUDA toolkit. A real build
# (`cargo build --features cuda`) needs the download.
log="$(mktemp)"
if DOCS_RS=1 cargo check --release --locked --features cuda -q 2>"$log"; then
  echo "the cuda feature type-checks"
else
  echo "the cuda feature does not compile here:"; tail -20 "$log"; exit 1
fi
echo "gpu_check passed"
