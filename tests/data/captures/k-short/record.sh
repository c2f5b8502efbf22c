#!/usr/bin/env bash
# Records this folder's capture afresh: gyrocal-sim --record on sim.yaml, the k-short campaign
# run against it on the real clock, then the captures and the run's results.json copied here
# (docs/simulator.md "Record and replay"). Usage: record.sh BUILD_DIR
set -euo pipefail
build="$(cd "$1" && pwd)"
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
pid=""
cleanup() {
    [ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT
cd "$here/../../../.."  # the header's config: names the file from the repository's root
"$build/sim/app/gyrocal-sim" --config tests/data/captures/k-short/sim.yaml \
    --record "$work/captures" >"$work/sim.out" 2>"$work/sim.err" &
pid=$!
for _ in $(seq 1 100); do
    [ -s "$work/sim.out" ] && break
    sleep 0.05
done
line="$(head -n 1 "$work/sim.out")"
[ -n "$line" ] || { cat "$work/sim.err" >&2; exit 1; }
"$here/run_against.sh" "$build/daemon/cli/gyrocal" "$build/plugins" "$line" "$work/run"
kill -TERM "$pid"
wait "$pid"
pid=""
cat "$work/sim.err" >&2
cp "$work/captures/"*.capture "$here/"
cp "$work/run/out/results.json" "$here/results.json"
echo "recorded: $(cd "$here" && ls ./*.capture results.json | tr '\n' ' ')"
