#!/usr/bin/env bash
# Builds the Python package `vbi` (python/, PyO3 abi3, maturin) into target/wheels: the native
# module and, inside the package (vbi/lib), the FMUs' shared libraries built from the same sources
# (the packager refuses libraries of another build). Needs `maturin` (the test venv has it).
set -euo pipefail
cd "$(dirname "$0")/.."
MATURIN=${MATURIN:-.venv/bin/maturin}
# the workspace's default members, as `cargo build --release` selects them: the FMU libraries
# built with the same features as the tests' (selecting only the two FMU crates would resolve
# other features and rebuild the whole tree)
cargo build --release
mkdir -p python/vbi/lib
cp target/release/libvbi_bridge.so target/release/libvbi_vehicle.so python/vbi/lib/
rm -f target/wheels/vbi-*.whl
"$MATURIN" build --release --quiet -m python/Cargo.toml -o target/wheels
ls target/wheels/vbi-*.whl
