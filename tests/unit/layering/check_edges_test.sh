#!/usr/bin/env bash
# The test of check_edges.sh: on a copy of the library folders (archive/ too) with one wrong
# include added, it must fail, naming the file, the include and the rule; and it must fail on a
# library folder without a row and on an include of a header no library holds.
#   check_edges_test.sh SOURCE_DIR TABLE
set -euo pipefail
fail() { echo "FAIL: $*" >&2; exit 1; }
src="${1:?usage: $0 SOURCE_DIR TABLE}"
table="${2:?usage: $0 SOURCE_DIR TABLE}"
checker="$(dirname "$0")/check_edges.sh"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for d in drivers sim procedures daemon archive records; do
    cp -r "$src/$d" "$work/$d"
done

# expect_failure WHAT MESSAGE: the checker fails on the copy, and MESSAGE is its only FAIL line.
expect_failure() {
    local what="$1" message="$2" rc=0 out
    out="$("$checker" "$work" "$table" 2>&1)" || rc=$?
    [ "$rc" -eq 1 ] || fail "$what: the checker exited $rc, not 1:"$'\n'"$out"
    grep -qxF "FAIL: $message" <<<"$out" || fail "$what: no line \"FAIL: $message\" in:"$'\n'"$out"
    [ "$(grep -c '^FAIL: ' <<<"$out")" -eq 1 ] || fail "$what: more than one failure:"$'\n'"$out"
    echo "$what: $message"
}

# The copy as it is passes: what follows fails for the one line each case adds.
"$checker" "$work" "$table" >/dev/null || fail "the unchanged copy does not pass"

# 1. Metrology including the report: upward, and not on metrology's row.
file="procedures/metrology/src/wrong_edge.cpp"
printf '// added by check_edges_test.sh\n#include "gyrocal/report/certificate_data.hpp"\n' \
    >"$work/$file"
table_abs="$(cd "$(dirname "$table")" && pwd)/$(basename "$table")"
expect_failure "a wrong include" \
    "$file:2 includes \"gyrocal/report/certificate_data.hpp\" of procedures/report: the table allows procedures/metrology to include drivers/base ($table_abs)"
rm "$work/$file"

# 2. An include of a header no library folder holds.
printf '#include "gyrocal/nowhere/x.hpp"\n' >"$work/procedures/engine/src/nowhere.cpp"
expect_failure "an unknown header" \
    "procedures/engine/src/nowhere.cpp:1 includes \"gyrocal/nowhere/x.hpp\", which no library folder holds"
rm "$work/procedures/engine/src/nowhere.cpp"

# 3. A new library folder without a row in the table.
mkdir -p "$work/procedures/newlib/src"
printf 'add_library(newlib src/a.cpp)\n' >"$work/procedures/newlib/CMakeLists.txt"
printf 'int a() { return 0; }\n' >"$work/procedures/newlib/src/a.cpp"
expect_failure "a library without a row" "$table_abs: no row for procedures/newlib"
