#!/usr/bin/env bash
# Campaign throughput (issue 17): campaigns/throughput_200.toml (200 driven runs, summary only)
# on 1 and 2 threads, side by side in one invocation, with each process's peak memory. The
# per-worker memory is the difference of the two peaks (the second worker's run state and
# capture); the runs per second come from the campaign's own summary line.
#
#   bash benches/campaign_throughput.sh [REPEATS]        (default 3; needs /usr/bin/time)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${TESTBED_SIM:-${CARGO_TARGET_DIR:-target}/release/testbed-sim}"
REPEATS="${1:-3}"
OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT

for rep in $(seq "$REPEATS"); do
  for threads in 1 2; do
    /usr/bin/time -f "%M" -o "$OUT/rss" "$BIN" campaign run campaigns/throughput_200.toml \
      --out "$OUT/t$threads" --threads "$threads" --force --quiet > "$OUT/log"
    rate=$(grep -o '([0-9.]* runs/s)' "$OUT/log" | tr -d '(' | cut -d' ' -f1)
    echo "$rep $threads $rate $(cat "$OUT/rss")" >> "$OUT/table"
  done
done
python3 - "$OUT/table" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
rate = {t: [float(r[2]) for r in rows if r[1] == t] for t in ("1", "2")}
rss = {t: [int(r[3]) for r in rows if r[1] == t] for t in ("1", "2")}
for t in ("1", "2"):
    print(f"{t} thread(s): {statistics.median(rate[t]):7.1f} runs/s (median of {len(rate[t])}: "
          f"{', '.join(f'{x:.1f}' for x in rate[t])}), peak RSS {statistics.median(rss[t]) / 1024:.1f} MiB")
ratios = [b / a for a, b in zip(rate["1"], rate["2"])]
print(f"2 threads / 1 thread: {statistics.median(ratios):.2f}× (per repeat: {', '.join(f'{x:.2f}' for x in ratios)})")
print(f"memory per extra worker: {(statistics.median(rss['2']) - statistics.median(rss['1'])) / 1024:.1f} MiB")
PY
