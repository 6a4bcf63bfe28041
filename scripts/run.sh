#!/usr/bin/env bash
# The main job on a fresh machine: installs the build prerequisite (libclang-dev, for bindgen in
# fmi-sys), builds everything in release mode, and runs the built-in default scenario
# (EC1 fatigue train type 1 with 3-DOF cars crossing the 59.4 m Pontelagoscuro equivalent beam,
# bridge and train as FMI 2.0 FMUs coupled by the strong co-simulation master).
# Then the fatigue assessment of the midspan chords under the standard traffic mix (`vbi assess`,
# 2D equivalent beam). Extra arguments go to `vbi run` instead (e.g. a scenario file, or -o DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/prereq.sh
vbi_prereqs
cargo build --release
if [ "$#" -eq 0 ]; then
  target/release/vbi run -o vbi-out
  # the question the tool exists for: fatigue life left, on the calibrated 3D frame
  exec target/release/vbi assess -o vbi-out/assess
fi
exec target/release/vbi run "$@"
