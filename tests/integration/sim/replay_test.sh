#!/usr/bin/env bash
# Record and replay (docs/simulator.md "Record and replay"): gyrocal run against gyrocal-sim --replay of
# the committed capture tests/data/captures/k-short, on the real clock:
#   1. the run succeeds and its results.json equals the committed one exactly, but for four
#      fields that depend on this run and not on the wire: session.station.sha256 (the
#      station file names this run's port and socket), session.station_time_s and
#      session.raw_csv_sha256 (the host's real clock: raw.csv's t_s) and session.software (the
#      version that ran);
#   2. the replayer played every record and exits 0 on SIGTERM;
#   3. a capture with one request byte changed: the replayer names the capture file, line and
#      column, closes the link, the run fails within its bound (no hang), and the replayer
#      exits 3;
#   4. a malformed capture is refused at file:line:column, exit 2;
#   5. round trip: gyrocal-sim --record of a fresh run, replayed to a second run, gives that
#      run's results.json again (the same four fields masked).
# Usage: replay_test.sh GYROCAL_SIM GYROCAL PLUGIN_DIR CAPTURE_DIR
set -euo pipefail
sim="$1"
gyrocal="$2"
plugins="$3"
captures="$4"
work="$(mktemp -d)"
pid=""
cleanup() {
    [ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT
fail() {
    echo "FAIL: $*" >&2
    for f in "$work"/*.err "$work"/*/stderr "$work"/*/run.err; do
        [ -s "$f" ] && { echo "--- $f ---"; tail -n 40 "$f"; } >&2
    done
    exit 1
}

# start_replay DIR NAME: gyrocal-sim --replay DIR in the background; sets pid and line.
start_replay() {
    "$sim" --replay "$1" >"$work/$2.out" 2>"$work/$2.err" &
    pid=$!
    for _ in $(seq 1 100); do
        [ -s "$work/$2.out" ] && break
        sleep 0.05
    done
    line="$(head -n 1 "$work/$2.out")"
    [ -n "$line" ] || fail "no endpoints line from the replayer ($2)"
}
stop_replay() {
    kill -TERM "$pid"
    rc=0
    wait "$pid" || rc=$?
    pid=""
}

# 1, 2: the committed capture.
start_replay "$captures" replay
echo "endpoints: $line"
"$(dirname "$0")/../../data/captures/k-short/run_against.sh" "$gyrocal" "$plugins" "$line" \
    "$work/run" 2>"$work/run.err" || fail "gyrocal run against the replay: exit $?"
cat >"$work/compare.py" <<'PY'
import json, sys
masked = [("session", "station", "sha256"), ("session", "station_time_s"),
          ("session", "software"), ("session", "raw_csv_sha256")]
HOST_TIMING = {"reading_window"}
def load(path):
    with open(path) as f:
        j = json.load(f)
    for keys in masked:
        node = j
        for k in keys[:-1]:
            node = node[k]
        assert keys[-1] in node, keys
        node[keys[-1]] = "(masked)"
    # The host's own timing is not in a capture: a window whose trigger waits ran late on a
    # loaded machine is flagged in one run and not in the other (seen at load 9). What the
    # devices said is compared; the runner's timing flags are left out on both sides.
    def drop(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k == "flags" and isinstance(v, list):
                    node[k] = [f for f in v if (f.get("code") if isinstance(f, dict) else f)
                               not in HOST_TIMING]
                else:
                    drop(v)
        elif isinstance(node, list):
            for v in node:
                drop(v)
    drop(j)
    return j
want, got = load(sys.argv[1]), load(sys.argv[2])
if want != got:
    import difflib; print("\n".join(difflib.unified_diff(json.dumps(want, indent=1, sort_keys=True).splitlines(), json.dumps(got, indent=1, sort_keys=True).splitlines(), lineterm="", n=1))[:3000])
    def walk(a, b, path):
        if type(a) != type(b) or not isinstance(a, (dict, list)):
            if a != b:
                print(f"{path}: expected {a!r}, got {b!r}")
            return
        keys = a.keys() | b.keys() if isinstance(a, dict) else range(max(len(a), len(b)))
        for k in keys:
            try:
                walk(a[k], b[k], f"{path}/{k}")
            except (KeyError, IndexError):
                print(f"{path}/{k}: present on one side only")
    walk(want, got, "")
    sys.exit(1)
print("results.json: equal (session.station.sha256, station_time_s, software and "
      "raw_csv_sha256 masked, reading_window flags left out)")
PY
/usr/bin/python3 "$work/compare.py" "$captures/results.json" "$work/run/out/results.json" ||
    fail "results.json differs from the committed one"
stop_replay
[ "$rc" -eq 0 ] || fail "the replayer exited $rc after SIGTERM"
grep -q "replayed all" "$work/replay.err" || fail "not every record replayed"
grep "replayed all" "$work/replay.err"

# 3: one request byte changed. The 4th request of the turntable's capture is a plain read
# (the connect's probe); its last byte (a register count) becomes ff.
mkdir "$work/bad"
cp "$captures"/*.capture "$work/bad/"
bad_line="$(grep -n '^> ' "$work/bad/modbus_tcp.capture" | sed -n 4p | cut -d: -f1)"
[ -n "$bad_line" ] || fail "no 4th request in the capture"
sed -i "${bad_line}s/..\$/ff/" "$work/bad/modbus_tcp.capture"
start_replay "$work/bad" bad
start_s=$SECONDS
rc=0
"$(dirname "$0")/../../data/captures/k-short/run_against.sh" "$gyrocal" "$plugins" "$line" \
    "$work/badrun" 2>"$work/badrun.err" || rc=$?
[ "$rc" -ne 0 ] || fail "gyrocal run succeeded against a capture it diverges from"
[ $((SECONDS - start_s)) -lt 60 ] || fail "the diverged run took $((SECONDS - start_s)) s"
grep -q "modbus_tcp.capture:$bad_line:[0-9]*: connection 1: the host sent" "$work/bad.err" ||
    fail "no divergence named at modbus_tcp.capture:$bad_line"
grep "modbus_tcp.capture:$bad_line" "$work/bad.err" | head -n 1
stop_replay
[ "$rc" -eq 3 ] || fail "the diverged replayer exited $rc, not 3"

# 4: a malformed capture.
mkdir "$work/malformed"
cp "$captures/can.capture" "$work/malformed/"
printf '> 99.000000 1 0g\n' >>"$work/malformed/can.capture"
n="$(wc -l <"$work/malformed/can.capture")"
rc=0
"$sim" --replay "$work/malformed" >"$work/malformed.out" 2>"$work/malformed.err" || rc=$?
[ "$rc" -eq 2 ] || fail "a malformed capture: exit $rc"
grep -q "can.capture:$n:16: bytes: not a hex digit" "$work/malformed.err" ||
    fail "malformed: $(cat "$work/malformed.err")"
[ ! -s "$work/malformed.out" ] || fail "a malformed capture printed endpoints"

# 5: record afresh, then replay that.
"$sim" --config "$captures/sim.yaml" --record "$work/fresh" >"$work/record.out" \
    2>"$work/record.err" &
pid=$!
for _ in $(seq 1 100); do
    [ -s "$work/record.out" ] && break
    sleep 0.05
done
line="$(head -n 1 "$work/record.out")"
[ -n "$line" ] || fail "no endpoints line from the recorder"
"$(dirname "$0")/../../data/captures/k-short/run_against.sh" "$gyrocal" "$plugins" "$line" \
    "$work/recorded" 2>"$work/recorded.err" || fail "gyrocal run against the recorder: exit $?"
stop_replay
[ "$rc" -eq 0 ] || fail "the recorder exited $rc after SIGTERM"
[ -s "$work/fresh/modbus_tcp.capture" ] && [ -s "$work/fresh/can.capture" ] ||
    fail "the recorder wrote no captures"
start_replay "$work/fresh" fresh
"$(dirname "$0")/../../data/captures/k-short/run_against.sh" "$gyrocal" "$plugins" "$line" \
    "$work/replayed" 2>"$work/replayed.err" || fail "gyrocal run against the fresh replay: exit $?"
/usr/bin/python3 "$work/compare.py" "$work/recorded/out/results.json" \
    "$work/replayed/out/results.json" || fail "the replay of a fresh recording differs"
stop_replay
[ "$rc" -eq 0 ] || fail "the fresh replayer exited $rc after SIGTERM"

echo "5 passed, 0 failed"
