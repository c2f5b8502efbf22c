#!/usr/bin/env bash
# The include graph of the libraries against the table of allowed edges (docs/layout.md "Layout":
# drivers/api <- drivers, sim, procedures <- daemon; issue 29 item 3).
#
#   check_edges.sh SOURCE_DIR TABLE   every `#include "gyrocal/..."` in a library folder names a
#                                     header of that library or of one the table allows it
#   check_edges.sh graph SOURCE_DIR   prints the edges the includes make, one line a library,
#                                     in the table's format (to write or review the table)
#
# A library folder is a folder under drivers/, sim/, procedures/, daemon/ or records/ (or
# archive/ itself) with a CMakeLists.txt and sources. An include is mapped to its library by the
# file it names: the folder whose include/ holds it (or its template, <header>.in, for a generated header), since
# several libraries share one prefix (gyrocal/api/, gyrocal/sim/, gyrocal/drivers/).
#
# TABLE: `library: library...` a line, `#` starts a comment. Every library folder has a row,
# every name in it is a library folder, and the rows form no cycle.
# Exit 0: holds; 1: broken, every offender listed with its file, its include and the rule.
set -euo pipefail
fail() { echo "FAIL: $*" >&2; exit 1; }

mode=check
if [ "${1:-}" = graph ]; then
    mode=graph
    shift
fi
src="${1:?usage: $0 SOURCE_DIR TABLE | graph SOURCE_DIR}"
table="${2:-}"
[ -d "$src" ] || fail "no folder $src"
if [ "$mode" = check ]; then
    [ -f "$table" ] || fail "no table $table"
    table="$(cd "$(dirname "$table")" && pwd)/$(basename "$table")"  # it is read after the cd
fi
cd "$src"

# A top-level client of the daemon's layer (archive/: gyrocal-archive, issue 26) is a library
# folder of its own.
libraries="$({ find drivers sim procedures daemon records -mindepth 2 -name CMakeLists.txt -printf '%h\n'
               find archive -maxdepth 1 -name CMakeLists.txt -printf '%h\n' 2>/dev/null || true; } |
    while read -r dir; do
        if [ -n "$(find "$dir" \( -name '*.cpp' -o -name '*.hpp' \) -print -quit)" ]; then
            echo "$dir"
        fi
    done | sort)"
[ -n "$libraries" ] || fail "no library folder under $src"

# "<header> <library>": every public header, by the path an include names it with.
owners="$(while read -r lib; do
    [ -d "$lib/include" ] || continue
    (cd "$lib/include" && find . -type f \( -name '*.hpp' -o -name '*.hpp.in' \) -printf '%P\n') |
        sed -e 's/\.in$//' -e "s|\$| $lib|"
done <<<"$libraries")"

# "<library> <file>:<line>:<header>": every include of a gyrocal header in a library's files.
includes="$(while read -r lib; do
    grep -rnoE --include='*.cpp' --include='*.hpp' --include='*.in' \
        '^[[:space:]]*#[[:space:]]*include[[:space:]]*"gyrocal/[^"]+"' "$lib" |
        sed -E "s|^([^:]+):([0-9]+):.*\"(gyrocal/[^\"]+)\"|$lib \\1:\\2:\\3|" || true
done <<<"$libraries")"

# One awk pass: owners, then the table (unless graph), then the includes, joined by markers.
{
    echo "@libraries"
    echo "$libraries"
    echo "@owners"
    echo "$owners"
    echo "@table"
    if [ "$mode" = check ]; then
        sed -e 's/#.*//' "$table"
    fi
    echo "@includes"
    echo "$includes"
} | awk -v mode="$mode" -v table="$table" '
    /^@/ { part = substr($0, 2); next }
    NF == 0 { next }
    part == "libraries" { is_lib[$1] = 1; order[++n_libs] = $1; next }
    part == "owners" { owner[$1] = $2; next }
    part == "table" {
        if ($1 !~ /:$/) { problems[++np] = table ": \"" $0 "\": expected \"library: library...\""; next }
        lib = substr($1, 1, length($1) - 1)
        if (lib in row) { problems[++np] = table ": " lib " has two rows" }
        row[lib] = 1
        if (!(lib in is_lib)) { problems[++np] = table ": " lib " is no library folder" }
        for (i = 2; i <= NF; ++i) {
            if (!($i in is_lib)) { problems[++np] = table ": " lib " allows " $i ", no library folder" }
            allowed[lib, $i] = 1; deps[lib] = deps[lib] " " $i
        }
        next
    }
    part == "includes" {
        lib = $1
        split($2, f, ":")   # file:line:header (no colon in our paths)
        header = f[3]
        if (!(header in owner)) {
            problems[++np] = f[1] ":" f[2] " includes \"" header "\", which no library folder holds"
            next
        }
        to = owner[header]
        if (to == lib) next
        used[lib, to] = 1
        if (mode == "check" && !((lib, to) in allowed)) {
            rule = deps[lib] == "" ? " nothing" : deps[lib]
            problems[++np] = f[1] ":" f[2] " includes \"" header "\" of " to \
                ": the table allows " lib " to include" rule " (" table ")"
        }
        next
    }
    # Depth-first over the table: a row reached again while on the path closes a cycle.
    function visit(lib,    k, list, m) {
        if (state[lib] == 2) return
        if (state[lib] == 1) { problems[++np] = table ": a cycle through " lib; return }
        state[lib] = 1
        m = split(deps[lib], list, " ")
        for (k = 1; k <= m; ++k) visit(list[k])
        state[lib] = 2
    }
    END {
        if (mode == "graph") {
            for (i = 1; i <= n_libs; ++i) {
                lib = order[i]; line = lib ":"
                for (j = 1; j <= n_libs; ++j) if ((lib, order[j]) in used) line = line " " order[j]
                print line
            }
            exit 0
        }
        for (i = 1; i <= n_libs; ++i) {
            if (!(order[i] in row)) problems[++np] = table ": no row for " order[i]
            visit(order[i])
        }
        for (i = 1; i <= np; ++i) print "FAIL: " problems[i] > "/dev/stderr"
        if (np > 0) exit 1
        # Allowed edges no include uses: harmless, but a sign the table could be tighter.
        for (i = 1; i <= n_libs; ++i) {
            m = split(deps[order[i]], list, " ")
            for (k = 1; k <= m; ++k)
                if (!((order[i], list[k]) in used)) print "note: " order[i] " -> " list[k] " is allowed, and no include uses it"
        }
        print n_libs " libraries: every include follows " table
    }'
