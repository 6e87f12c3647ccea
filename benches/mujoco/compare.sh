#!/usr/bin/env bash
# Real-time factor of testbed-sim's braked_slope scenario against a MuJoCo model of the same
# testbed (testbed.xml, stepped by testbed.c), run alternately on the same machine so that the
# ratio does not depend on how fast the machine is at the moment. testbed-sim is timed twice:
# its step loop without recording (as it reports it), and the whole process writing the MCAP
# (start-up and file included). MuJoCo's figure is its step loop alone.
#
# It also times the mechanism alone in both engines, the floor under each one's step: rapier's
# multibody of the testbed with nothing else (examples/rapier_chain.rs, 4 PGS iterations), and
# MuJoCo's model stripped the same way (testbed_mujoco ... bare).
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
  "$venv/bin/pip" install --quiet "mujoco==4.0.1"
fi
mj="$("$venv/bin/python" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')"
lib="$(ls "$mj"/libmujoco.so.* | head -n 1)"
exe="$target/testbed_mujoco"
gcc -O2 -o "$exe" "$here/testbed.c" -I"$mj/include" "$lib" -Wl,-rpath,"$mj" -lm
# TESTBED_SIM names an already built binary (CI passes the one it tested); otherwise build it.
sim="${TESTBED_SIM:-}"
if [ -z "$sim" ]; then
  cargo build --release --quiet
  sim="$target/release/testbed-sim"
fi
chain="$target/release/examples/rapier_chain"
cargo build --release --quiet --example rapier_chain

ours=()
recorded=()
theirs=()
chain_ours=()
chain_theirs=()
mcap="$(mktemp --suffix=.mcap)"
trap 'rm -f "$mcap"' EXIT
for _ in $(seq "$rounds"); do
  ours+=("$("$sim" run scenarios/braked_slope.toml --no-record | sed -n 's/.*real-time factor \([0-9.]*\).*/\1/p')")
  # Bash's own clock: timing with $(date) forked two processes and added about 4 ms.
  t0="$EPOCHREALTIME"
  "$sim" run scenarios/braked_slope.toml --out "$mcap" --force --quiet >/dev/null
  t1="$EPOCHREALTIME"
  recorded+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.1f", 3.0 / (b - a)}')")
  theirs+=("$("$exe" "$here/testbed.xml" 1 | sed -n 's/.*real-time factor \([0-9.]*\);.*/\1/p')")
  chain_ours+=("$("$chain" 1 | sed -n 's/.*4 PGS.*real-time factor \([0-9.]*\);.*/\1/p')")
  chain_theirs+=("$("$exe" "$here/testbed.xml" 1 bare | sed -n 's/.*real-time factor \([0-9.]*\);.*/\1/p')")
done
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
a="$(median "${ours[@]}")"
r="$(median "${recorded[@]}")"
b="$(median "${theirs[@]}")"
ca="$(median "${chain_ours[@]}")"
cb="$(median "${chain_theirs[@]}")"
echo "testbed-sim, no recording, step loop:    ${ours[*]}"
echo "testbed-sim, MCAP, whole process:        ${recorded[*]}"
echo "MuJoCo, step loop:                       ${theirs[*]}"
echo "mechanism alone, rapier:                 ${chain_ours[*]}"
echo "mechanism alone, MuJoCo:                 ${chain_theirs[*]}"
awk -v a="$a" -v r="$r" -v b="$b" -v ca="$ca" -v cb="$cb" 'BEGIN {
  printf "median real-time factors: testbed-sim %.1fx (MCAP, whole process %.1fx), MuJoCo %.1fx\n", a, r, b
  printf "ratio to MuJoCo: %.2f (MCAP, whole process %.2f)\n", a / b, r / b
  printf "mechanism alone: rapier %.1fx, MuJoCo %.1fx, ratio %.2f; rapier alone against the full MuJoCo model %.2f\n", ca, cb, ca / cb, ca / b
}'
