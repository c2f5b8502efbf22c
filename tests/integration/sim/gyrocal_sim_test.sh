#!/usr/bin/env bash
# gyrocal-sim as a separate process, read by an independent Modbus client (mbpoll):
#   1. it prints one JSON line naming its endpoints;
#   2. mbpoll reads the documented holding registers over TCP (status 37: ready, in position,
#      remote) and commands a move through the command block, then reads the position back;
#   3. SIGTERM stops it with exit status 0; SIGINT likewise;
#   4. a bad config is reported at file:line:column with exit status 2.
# Usage: gyrocal_sim_test.sh GYROCAL_SIM CONFIG
set -euo pipefail
sim="$1"
config="$2"
work="$(mktemp -d)"
pid=""
cleanup() {
    [ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT
# The simulator's stderr goes to files; a failure shows them, where a sanitizer report would be.
fail() {
    echo "FAIL: $*" >&2
    for f in "$work"/err*; do
        [ -s "$f" ] && { echo "--- $(basename "$f") ---"; cat "$f"; } >&2
    done
    exit 1
}

command -v mbpoll >/dev/null || fail "mbpoll is not installed (scripts/test installs it)"

# ×100 so that a one-second move takes ten milliseconds of wall time.
"$sim" --config "$config" --speed 100 >"$work/out" 2>"$work/err" &
pid=$!
for _ in $(seq 1 100); do
    [ -s "$work/out" ] && break
    sleep 0.05
done
line="$(head -n 1 "$work/out")"
[ -n "$line" ] || fail "no endpoints line; stderr: $(cat "$work/err")"
echo "endpoints: $line"
port="$(sed -n 's/.*"modbus_tcp":"127\.0\.0\.1:\([0-9]*\)".*/\1/p' <<<"$line")"
[ -n "$port" ] || fail "no modbus_tcp endpoint in: $line"
for key in modbus_rtu line serial_gyro env_rtu can; do
    grep -q "\"$key\":\"" <<<"$line" || fail "no $key endpoint in: $line"
done

poll() { timeout 10 mbpoll -m tcp -a 1 -0 -1 -p "$port" "$@" 127.0.0.1; }

# Status register 0: ready (1) + in position (4) + remote (32) = 37.
status="$(poll -r 0 -c 1 -t 4)"
grep -q '^\[0\]:[[:space:]]*37$' <<<"$status" || fail "status: $status"

# Command block at 100: target 32.0 (0x4040 0 0 0 = 16448 0 0 0), rate 60.0 (0x404E = 16462),
# pointing 0, code 1 (move_to), seq 1.
timeout 10 mbpoll -m tcp -a 1 -0 -r 100 -t 4 -p "$port" 127.0.0.1 \
    16448 0 0 0 16462 0 0 0 0 1 1 >/dev/null || fail "write of the command block"
# 32° at 60 °/s with 120 °/s²: 0.5 + 0.033 + 0.5 s = 1.03 s of station time, 10 ms at ×100.
sleep 0.5
ack="$(poll -r 15 -c 2 -t 4)"
grep -q '^\[15\]:[[:space:]]*0$' <<<"$ack" || fail "command_result: $ack"
grep -q '^\[16\]:[[:space:]]*1$' <<<"$ack" || fail "command_ack: $ack"
# position_mdeg (35, int32, big-endian words): 32° = 32000 m°.
mdeg="$(poll -r 35 -c 1 -t 4:int -B)"
grep -q '^\[35\]:[[:space:]]*32000$' <<<"$mdeg" || fail "position_mdeg: $mdeg"

kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
pid=""
[ "$rc" -eq 0 ] || fail "exit status $rc after SIGTERM"
grep -q "SIGTERM" "$work/err" || fail "no stop message: $(cat "$work/err")"

"$sim" --config "$config" >"$work/out2" 2>"$work/err2" &
pid=$!
for _ in $(seq 1 100); do
    [ -s "$work/out2" ] && break
    sleep 0.05
done
kill -INT "$pid"
rc=0
wait "$pid" || rc=$?
pid=""
[ "$rc" -eq 0 ] || fail "exit status $rc after SIGINT"

# A bad config: an unknown key at line 3, column 5.
printf 'sim:\n  gyro:\n    tilt_degs: 0.1\n' >"$work/bad.yaml"
rc=0
"$sim" --config "$work/bad.yaml" >"$work/out3" 2>"$work/err3" || rc=$?
[ "$rc" -eq 2 ] || fail "bad config exit status $rc"
grep -q "bad.yaml:3:5: sim.gyro.tilt_degs: unknown key" "$work/err3" || fail "$(cat "$work/err3")"
[ ! -s "$work/out3" ] || fail "a bad config printed endpoints"

echo "1 passed, 0 failed"
