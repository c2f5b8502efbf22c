#!/usr/bin/env bash
# A manual page renders without a single warning, as lintian renders it (man --warnings) and
# under groff's every warning (-ww), and lexgrog finds its NAME line (whatis, apropos).
# Usage: check_man_page.sh PAGE   (the roff the build renders, build/man/NAME.SECTION)
set -euo pipefail
page="$1"
[ -f "$page" ] || { echo "FAIL: $page not built" >&2; exit 1; }
fail=0
check() {
    local what="$1"
    shift
    local err
    err="$("$@" 2>&1 >/dev/null)" || { echo "FAIL: $what exited $?: $err" >&2; fail=1; return; }
    if [ -n "$err" ]; then
        echo "FAIL: $what warns:" >&2
        printf '%s\n' "$err" >&2
        fail=1
    fi
}
check "man --warnings" env LC_ALL=C.UTF-8 MANROFFSEQ='' MANWIDTH=80 \
    man --warnings -E UTF-8 -l -Tutf8 "$page"
# -Kutf8: the pages are UTF-8 (°, ″); groff reads Latin-1 unless told.
check "groff -ww" groff -Kutf8 -ww -man -z "$page"
lexgrog "$page" >/dev/null || { echo "FAIL: lexgrog finds no NAME section in $page" >&2; fail=1; }
[ "$fail" -eq 0 ] && echo "$(basename "$page"): no warnings"
exit "$fail"
