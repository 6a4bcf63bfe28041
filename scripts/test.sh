#!/usr/bin/env bash
# Installs what the tests need and runs every test. This is the README's test command; .ci/run calls it.
#   - libclang-dev (bindgen in fmi-sys needs it) via apt when missing
#   - chromium-headless-shell via apt when no headless Chromium is found (the report's browser test)
#   - a Python venv in .venv with the pinned packages of tests/requirements.txt (fmpy, pythonfmu,
#     libcosimpy, scipy, rainflow, fatpack, pytest, numpy, websocket-client, html5lib, maturin,
#     pandas, ray)
#   - the Python package `vbi` (python/, scripts/build-wheel.sh) built and installed into .venv
#   - cargo fmt --check, cargo clippy -D warnings, cargo doc -D warnings, release build, Rust tests,
#     Python tests (fmpy, pythonfmu, libcosim)
set -euo pipefail
cd "$(dirname "$0")/.."

source scripts/prereq.sh
vbi_prereqs
vbi_browser_prereq

PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, pythonfmu, pytest, numpy, scipy, libcosimpy, rainflow, fatpack, websocket, html5lib, pandas, ray" 2>/dev/null \
   || ! cmp -s tests/requirements.txt .venv/.requirements 2>/dev/null; then
  echo "== creating .venv with tests/requirements.txt"
  rm -rf .venv
  "$PY" -m venv .venv
  .venv/bin/pip install -q --upgrade pip >/dev/null
  .venv/bin/pip install -q -r tests/requirements.txt
  cp tests/requirements.txt .venv/.requirements
fi

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --release --workspace --all-targets -- -D warnings
echo "== cargo doc (warnings denied: a broken doc link fails)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace --quiet
echo "== cargo build --release"
cargo build --release
echo "== cargo test --release"
cargo test --release
echo "== the Python package (maturin, abi3 wheel) into .venv"
scripts/build-wheel.sh
.venv/bin/pip install -q --force-reinstall --no-deps target/wheels/vbi-*-cp39-abi3-*.whl
echo "== python tests (fmpy, pythonfmu, libcosim, the report in a headless Chromium, the vbi package, Ray)"
.venv/bin/python -m pytest -q -rs tests/python
