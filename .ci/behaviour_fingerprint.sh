#!/usr/bin/env bash
# What a change that must not alter behaviour keeps, beyond .ci/recording_hashes.sh: identify on
# the shipped samples (record, joint samples, JSON) and on a recording, the estimator run's
# summary, the small campaign's summary.csv, and the --help of predict, grid and sweep.
# Usage: bash .ci/behaviour_fingerprint.sh BINARY OUT   (then diff two OUTs; OUT.camp/ keeps the
# campaign's files, whose summary.parquet carries the campaign digest)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="$(realpath "$1")"; OUT="$(realpath -m "$2")"
# Fixed paths: records and JSON name their input files.
D=/tmp/testbed-sim-fingerprint; rm -rf "$D"; mkdir -p "$D"
{
bash .ci/recording_hashes.sh "$BIN"
ls assets/samples/
"$BIN" identify --plate assets/samples/plate_synthetic.csv --shear assets/samples/shear_synthetic.csv \
  --shear-area-m2 0.01 --density-kg-m3 1500 --id my-regolith --out "$D/rec.toml" --samples "$D/samples.csv" \
  --format json > "$D/ident.json" 2>&1 || true
sha256sum "$D/rec.toml" "$D/samples.csv" "$D/ident.json" | sed "s#$D/##"
"$BIN" run scenarios/braked_slope.toml --out "$D/bs.mcap" --quiet >/dev/null
"$BIN" identify --recording "$D/bs.mcap" --analogue viking-vl1 --body mars --kind real --id vl1-rig \
  --out "$D/vl1.toml" --format json > "$D/ident_rig.json" 2>&1 || true
sha256sum "$D/vl1.toml" "$D/ident_rig.json" | sed "s#$D/##"
"$BIN" run scenarios/estimator_driven.toml --no-record > "$D/est.txt" 2>&1
grep -v "real-time" "$D/est.txt" | sha256sum | sed 's/-/estimator summary text/'
"$BIN" campaign run campaigns/driven_slip_load.toml --out "$D/camp" --quiet > /dev/null
sha256sum "$D/camp/summary.csv" | sed "s#$D/##"
cp "$BIN" "$D/testbed-sim"
for c in predict grid sweep; do "$D/testbed-sim" $c --help | sha256sum | sed "s/-/help $c/"; done
} > "$OUT"
rm -rf "$OUT.camp"; cp -r "$D/camp" "$OUT.camp"
rm -rf "$D"
