#!/usr/bin/env bash
# How much a kill loses (issue 16): a 30 s braked_slope run is frozen (SIGSTOP) when its partial
# recording reaches each size given (bytes), the file is copied as a SIGKILL would leave it,
# then the run is stopped by SIGINT, which reports the simulated time it reached; `recover`
# says how many seconds the copy holds. Usage: benches/kill_loss.sh [BYTES...]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${TESTBED_SIM:-${CARGO_TARGET_DIR:-/var/tmp/testbed-sim-target}/release/testbed-sim}"
DIR="$(mktemp -d)"
trap 'rm -rf "$DIR"' EXIT
sed 's/^duration_s = 3.0/duration_s = 30.0/' scenarios/braked_slope.toml > "$DIR/long.toml"
for size in "${@:-2000000 5000000 9000000}"; do
  for s in $size; do
    rm -f "$DIR"/k*.mcap "$DIR/copy.mcap"
    "$BIN" run "$DIR/long.toml" --out "$DIR/k.mcap" --force --quiet 2> "$DIR/err.txt" > /dev/null &
    pid=$!
    while [ "$(stat -c %s "$DIR/k.partial.mcap" 2>/dev/null || echo 0)" -lt "$s" ]; do sleep 0.02; done
    kill -STOP $pid; cp "$DIR/k.partial.mcap" "$DIR/copy.mcap"; kill -INT $pid; kill -CONT $pid
    wait $pid || true
    reached=$(grep -o 't = [0-9.]*' "$DIR/err.txt" | head -1 | grep -o '[0-9.]*$')
    echo "at $s bytes: reached $reached s; $("$BIN" recover "$DIR/copy.mcap" "$DIR/rec.mcap" --force | sed 's/ (.*//')"
  done
done
