#!/usr/bin/env bash
# Real-time factor of testbed-sim's braked_slope scenario (no recording) against a MuJoCo model
# of the same testbed (testbed.xml, stepped by testbed.c), run alternately on the same machine
# so that the ratio does not depend on how fast the machine is at the moment.
#
# Needs Python 3 with venv and pip (the `mujoco` wheel from PyPI ships libmujoco and its
# headers) and gcc. Run from the repository root: bash benches/mujoco/compare.sh [ROUNDS]
set -euo pipefail

rounds="${1:-10}"
here="$(cd "$(dirname "$0")" && pwd)"
venv="${MUJOCO_VENV:-${TMPDIR:-/tmp}/testbed-sim-mujoco-venv}"
target="${CARGO_TARGET_DIR:-target}"

if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet "mujoco>=3.2"
fi
mj="$("$venv/bin/python" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')"
lib="$(ls "$mj"/libmujoco.so.* | head -n 1)"
exe="$target/testbed_mujoco"
gcc -O2 -o "$exe" "$here/testbed.c" -I"$mj/include" "$lib" -Wl,-rpath,"$mj" -lm
cargo build --release --quiet
sim="$target/release/testbed-sim"

ours=()
theirs=()
for _ in $(seq "$rounds"); do
  ours+=("$("$sim" run scenarios/braked_slope.toml --no-record | sed -n 's/.*real-time factor \([0-9.]*\).*/\1/p')")
  theirs+=("$("$exe" "$here/testbed.xml" 1 | sed -n 's/.*real-time factor \([0-9.]*\);.*/\1/p')")
done
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
a="$(median "${ours[@]}")"
b="$(median "${theirs[@]}")"
echo "testbed-sim (rapier) real-time factors: ${ours[*]}"
echo "MuJoCo real-time factors:               ${theirs[*]}"
awk -v a="$a" -v b="$b" 'BEGIN {printf "median: testbed-sim %.1fx, MuJoCo %.1fx; ratio %.2f\n", a, b, a / b}'
