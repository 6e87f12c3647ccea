#!/usr/bin/env bash
# sha256 of the scenario recordings (scenarios/*.toml, the rover_* ones by `rover run`, scenarios/driven_slip_sweep/*.toml,
# each at its own seed) and of each validation suite's validation.json without its wall_s fields:
# the fingerprint a change that must not alter behaviour keeps.
# Usage: bash .ci/recording_hashes.sh [BINARY]   (default: target/release/testbed-sim)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${1:-${CARGO_TARGET_DIR:-target}/release/testbed-sim}"
D="$(mktemp -d)"
trap 'rm -rf "$D"' EXIT
for s in scenarios/*.toml scenarios/driven_slip_sweep/*.toml; do
  n="$(echo "$s" | tr / _)"
  case "$(basename "$s")" in
    rover_*) "$BIN" rover run "$s" --out "$D/$n.mcap" --quiet --force >/dev/null ;;
    *) "$BIN" run "$s" --out "$D/$n.mcap" --quiet --force >/dev/null ;;
  esac
  (cd "$D" && sha256sum "$n.mcap")
done
"$BIN" validate --quiet --report "$D/val" >/dev/null
# One report per suite of scenarios/validation/ (default, moved_soil).
python3 - "$D"/val/*/validation.json <<'PY'
import hashlib, json, os, sys
def strip(o):
    if isinstance(o, dict): return {k: strip(v) for k, v in o.items() if k != "wall_s"}
    if isinstance(o, list): return [strip(v) for v in o]
    return o
for path in sys.argv[1:]:
    doc = strip(json.load(open(path)))
    suite = os.path.basename(os.path.dirname(path))
    print(hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest(), f" {suite}/validation.json (no wall_s)")
PY
