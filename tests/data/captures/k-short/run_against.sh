#!/usr/bin/env bash
# Runs the k-short campaign with `gyrocal run` against a gyrocal-sim that is already serving
# (recording or replaying): reads its endpoints line, writes the station file from
# station.yaml.in, and runs procedure.yaml in WORK. Used by record.sh and by the replay test.
# Usage: run_against.sh GYROCAL PLUGIN_DIR ENDPOINTS_LINE WORK
set -euo pipefail
gyrocal="$1"
plugins="$2"
line="$3"
work="$4"
here="$(cd "$(dirname "$0")" && pwd)"
protocols="$(cd "$here/../../../../config/protocols" && pwd)"
read -r port can < <(/usr/bin/python3 -c '
import json, sys
e = json.loads(sys.argv[1])
print(e["modbus_tcp"].rsplit(":", 1)[1], e["can"])' "$line")
mkdir -p "$work"
sed -e "s|@MODBUS_PORT@|$port|" -e "s|@CAN_SOCKET@|$can|" -e "s|@PROTOCOLS@|$protocols|g" \
    "$here/station.yaml.in" >"$work/station.yaml"
cp "$here/procedure.yaml" "$work/procedure.yaml"
# Relative names, a fixed session id and date: results.json names the files as given.
cd "$work"
timeout 120 "$gyrocal" run --station station.yaml --procedure procedure.yaml --out out \
    --session-id k-short --date 2026-01-05 --instrument-model sim --instrument-serial 1 \
    --operator replay --yes --plugins "$plugins" --json >stdout.json
