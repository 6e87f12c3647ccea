#!/usr/bin/env bash
# Instruction counts of the testbed's step (valgrind's callgrind): a guard against speed
# regressions that this machine's 2-3x drift in wall time cannot give. Prints, for a scenario
# run for SECONDS without recording, the instructions per step of the whole step loop
# (run_built), of the soil (soil_contact::step, all feet) and of rapier (PhysicsWorld::step),
# and the soil's share of rapier's step (issue 29's goal: 0.25). Gates nothing.
# Usage: bash benches/instructions.sh [BINARY] [SCENARIO] [SECONDS]
#   (defaults: target/release/testbed-sim, scenarios/braked_slope.toml, 3: its whole run)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="$(realpath "${1:-${CARGO_TARGET_DIR:-target}/release/testbed-sim}")"
SCENARIO="${2:-scenarios/braked_slope.toml}"
SECONDS_RUN="${3:-3}"
if ! command -v valgrind >/dev/null || ! command -v callgrind_annotate >/dev/null; then
  echo "instructions: valgrind (callgrind) is not installed; no counts" >&2
  exit 0
fi
D="$(mktemp -d)"
trap 'rm -rf "$D"' EXIT
sed "s/^duration_s = .*/duration_s = $SECONDS_RUN/" "$SCENARIO" > "$D/run.toml"
valgrind --tool=callgrind --callgrind-out-file="$D/cg.out" "$BIN" run "$D/run.toml" --no-record --quiet \
  >/dev/null 2>"$D/valgrind.txt"
callgrind_annotate --inclusive=yes "$D/cg.out" > "$D/annotated.txt" 2>/dev/null
python3 - "$D/annotated.txt" "$SCENARIO" "$SECONDS_RUN" <<'PY'
import re, sys
text, scenario, seconds = open(sys.argv[1]).read(), sys.argv[2], sys.argv[3]
# The steps: the calls of rapier's step (one per step), as callgrind counted them.
calls = re.search(r"=> \S*:rapier3d::pipeline::physics_world::PhysicsWorld::step \(([\d,]+)x\)", text)
steps = int(calls.group(1).replace(",", ""))
def inclusive(symbol):
    # The function's own summary line: "N (p%)  file:symbol [binary]", not its call sites.
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+) \([\d.]+%\)\s+\S*:" + re.escape(symbol) + r" \[", line)
        if m:
            return int(m.group(1).replace(",", ""))
    sys.exit(f"instructions: {symbol} not found in callgrind's output")
total = int(re.search(r"([\d,]+) \([\d.]+%\)\s+PROGRAM TOTALS", text).group(1).replace(",", ""))
loop = inclusive("testbed_simulator::sim::run::run_built")
soil = inclusive("testbed_simulator::sim::soil_contact::step")
rapier = inclusive("rapier3d::pipeline::physics_world::PhysicsWorld::step")
print(f"instructions (callgrind), {scenario} for {seconds} s, {steps} steps, no recording:")
print(f"  whole process {total / steps:10.0f} per step")
print(f"  step loop     {loop / steps:10.0f} per step (run_built)")
print(f"  soil          {soil / steps:10.0f} per step (soil_contact::step, every foot)")
print(f"  rapier        {rapier / steps:10.0f} per step (PhysicsWorld::step)")
print(f"  soil / rapier {soil / rapier:10.2f} (issue 29's goal: 0.25)")
PY
