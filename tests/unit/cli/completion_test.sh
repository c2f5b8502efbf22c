#!/bin/bash
# The bash completion the build generates (build/completion/gyrocal): it parses, and completing
# with it gives the command names after `gyrocal` and the current command's options.
# usage: completion_test.sh SCRIPT
set -u
script=$1
fail=0

bash -n "$script" || { echo "FAIL: bash -n $script"; exit 1; }
# shellcheck source=/dev/null
source "$script"

# expect "WORD..." "EXPECTED": complete the last word of the command line.
expect() {
    local expected=$1
    shift
    COMP_WORDS=("$@")
    COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
    COMPREPLY=()
    _gyrocal
    local got="${COMPREPLY[*]}"
    if [ "$got" != "$expected" ]; then
        echo "FAIL: '$*': expected '$expected', got '$got'"
        fail=1
    else
        echo "ok: '$*' -> '$got'"
    fi
}

expect "run" gyrocal ru
expect "--station" gyrocal run --sta
expect "start status" gyrocal sta
expect "start status" gyrocal --socket /tmp/s sta
expect "--socket" gyrocal --so
expect "--immediate" gyrocal pause s-1 --im
expect "--journal --json" gyrocal verify s-1 --j
expect "" gyrocal run --operator A
# A command with commands under it (docs/console.md "Tokens") completes their names, right after it.
expect "create" gyrocal token cr
expect "create" gyrocal key cr
expect "standards" gyrocal records sta
expect "list" gyrocal --socket /tmp/s token l
expect "" gyrocal token revoke l
# A FILE option's value completes file names.
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
touch "$dir/station.yaml"
expect "$dir/station.yaml" gyrocal run --station "$dir/sta"
expect "$dir/station.yaml" gyrocal analyze "$dir/sta"
# A SESSION operand is not a file.
expect "" gyrocal watch "$dir/sta"
# No command named `completion`: it is hidden.
expect "" gyrocal completio

exit $fail
