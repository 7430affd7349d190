#!/usr/bin/env bash
# The Python bindings (bindings/python): build the wheel with maturin, install it in a fresh
# virtual environment, run the pytest suite (Gymnasium's checker, vector = n singles, the
# Rust-parity episode, errors). `.ci/run` runs it; by hand:
#   bash scripts/python_check.sh [VENV_DIR]        (default target/py-check)
# Needs python3 (3.9+) with venv, and the network for pip the first time.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${1:-target/py-check}
python3 -m venv "$venv"
# shellcheck disable=SC1091
. "$venv/bin/activate"
pip install -q --disable-pip-version-check maturin==1.16.0 numpy==2.4.6 gymnasium==1.4.0 pytest==9.2.0
rm -rf target/wheels
(cd bindings/python && cargo fmt --check)
(cd bindings/python && cargo clippy --release --locked --all-targets -- -D warnings)
maturin build --release --locked -m bindings/python/Cargo.toml -o target/wheels
pip install -q --force-reinstall --no-deps target/wheels/avn-*.whl
# Tests import the installed wheel, not the source folder (run outside bindings/python/python).
(cd bindings/python && python -m pytest -q tests)
python examples/python/random_agent.py
