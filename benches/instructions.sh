#!/usr/bin/env bash
# Instruction counts of the testbed's step (valgrind's callgrind): a guard against speed
# regressions that this machine's 2-3x drift in wall time cannot give. Prints, for a scenario
# run for SECONDS without recording, the instructions per step of the whole step loop
# (run_built), of the soil (soil_contact::step, all feet) and of rapier (PhysicsWorld::step),
# and the ratio of the soil's to rapier's (issue 29's goal: 0.25). Gates nothing (.ci/run goes
# on if it fails).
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
if ! valgrind --tool=callgrind --callgrind-out-file="$D/cg.out" "$BIN" run "$D/run.toml" --no-record --quiet \
  >/dev/null 2>"$D/valgrind.txt"; then
  cat "$D/valgrind.txt" >&2
  exit 1
fi
callgrind_annotate --inclusive=yes "$D/cg.out" > "$D/annotated.txt"
python3 - "$D/annotated.txt" "$SCENARIO" "$SECONDS_RUN" <<'PY'
import re, sys
text, scenario, seconds = open(sys.argv[1]).read(), sys.argv[2], sys.argv[3]
count = lambda s: int(s.replace(",", ""))
# The steps: the calls of rapier's step (one per step), summed over its call sites as
# callgrind counted them (shown where the caller's source is annotated).
calls = re.findall(r"=> \S*:rapier3d::pipeline::physics_world::PhysicsWorld::step \(([\d,]+)x\)", text)
if not calls:
    sys.exit("instructions: no call count of PhysicsWorld::step in callgrind's output (a binary without line tables?)")
steps = sum(count(c) for c in calls)
def inclusive(symbol):
    # The function's own summary lines, "N (p%)  file:symbol [binary]" (one per source file
    # its inlined code came from), not its call sites.
    pattern = r"\s*([\d,]+) \(\s*[\d.]+%\)\s+\S*:" + re.escape(symbol) + r" \["
    found = [count(m.group(1)) for m in (re.match(pattern, l) for l in text.splitlines()) if m]
    if not found:
        sys.exit(f"instructions: {symbol} not found in callgrind's output")
    return sum(found)
total = count(re.search(r"([\d,]+) \(\s*[\d.]+%\)\s+PROGRAM TOTALS", text).group(1))
loop = inclusive("testbed_simulator::sim::run::run_built")
soil = inclusive("testbed_simulator::sim::soil_contact::step")
rapier = inclusive("rapier3d::pipeline::physics_world::PhysicsWorld::step")
print(f"instructions (callgrind), {scenario} for {seconds} s, {steps} steps, no recording:")
print(f"  whole process {total / steps:10.0f} per step")
print(f"  step loop     {loop / steps:10.0f} per step (run_built)")
print(f"  soil          {soil / steps:10.0f} per step (soil_contact::step, every foot)")
print(f"  rapier        {rapier / steps:10.0f} per step (PhysicsWorld::step)")
print(f"  soil / rapier {soil / rapier:10.2f} (the ratio of the two; issue 29's goal: 0.25)")
PY
