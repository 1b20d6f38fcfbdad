#!/usr/bin/env bash
# The cost of a step against the number of features in view, with max_features null: the first 8
# frames of examples/scenes/wall-dense.json (about 1,100 points in view) run with
# target_measured = N, so that N features are initialised at once and measured every frame.
# Prints the features in the state, the median measured, the median step (the report's timing)
# and the health's warnings. Run by hand from the repository root after `cargo build --release`:
#
#   bash benches/large-maps.sh [N ...]        (default: 100 200 300 400 500 600 700)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${MONOSLAM:-target/release/monoslam}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" simulate examples/scenes/wall-dense.json --tracks "$tmp/all.txt" --truth "$tmp/truth.tum" >/dev/null
awk '$1 < 8' "$tmp/all.txt" >"$tmp/tracks.txt"
for n in "${@:-100 200 300 400 500 600 700}"; do
    for m in $n; do
        echo "{\"max_features\": null, \"target_measured\": $m, \"max_missed\": 1000}" >"$tmp/filter.json"
        "$bin" run --config examples/scenes/wall-dense.json --filter "$tmp/filter.json" --truth "$tmp/truth.tum" \
            --init-from-truth --report "$tmp/report.json" "$tmp/tracks.txt" >/dev/null
        python3 - "$tmp/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
f = r["per_frame"]
measured = sorted(x["measured"] for x in f[1:])[len(f[1:]) // 2]
kinds = [w["kind"] for w in r["health"]["warnings"]]
print(f"features {f[-1]['features_in_state']:4}  measured {measured:4}  step {r['timing']['step_ms_median']:8.1f} ms  warnings {kinds}")
PY
    done
done
