#!/bin/bash
# The installed programs' own command lines (issue 15): `--help` prints the options on stdout
# and exits 0; an unknown option exits 2 with a message on stderr that names it.
# usage: program_options_test.sh GYROCAL GYROCALD GYROCAL_SIM
set -u
fail=0
out=$(mktemp)
err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT

# check NAME EXPECTED_CODE STREAM TEXT COMMAND...
check() {
    local name=$1 code=$2 stream=$3 text=$4
    shift 4
    "$@" >"$out" 2>"$err"
    local got=$?
    if [ "$got" -ne "$code" ]; then
        echo "FAIL: $name: exit $got, expected $code"
        fail=1
    elif ! grep -qF -- "$text" "${!stream}"; then
        echo "FAIL: $name: '$text' not in its $stream"
        fail=1
    else
        echo "ok: $name"
    fi
}

gyrocal=$1 gyrocald=$2 sim=$3
check "gyrocal --help" 0 out "run" "$gyrocal" --help
check "gyrocal run --help" 0 out "--station" "$gyrocal" run --help
check "gyrocal run --no-such-option" 2 err "--no-such-option" "$gyrocal" run --no-such-option
check "gyrocald --help" 0 out "--config" "$gyrocald" --help
check "gyrocald --no-such-option" 2 err "--no-such-option" "$gyrocald" --no-such-option
check "gyrocald without --config" 2 err "--config" "$gyrocald"
check "gyrocal-sim --help" 0 out "--replay" "$sim" --help
check "gyrocal-sim --no-such-option" 2 err "--no-such-option" "$sim" --no-such-option
check "gyrocal-sim --speed 0" 2 err "--speed" "$sim" --config x.yaml --speed 0
exit $fail
