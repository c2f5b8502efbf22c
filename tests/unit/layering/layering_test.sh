#!/usr/bin/env bash
# The dependency rule of docs/layout.md "Layout" as the link lines see it, one check a mode
# (tests/unit/layering/CMakeLists.txt says where LINKS comes from). The includes are
# check_edges.sh's, against the table allowed_edges.txt.
#   targets SOURCE_DIR LINKS  no CMakeLists.txt under drivers/ names a sim target, and no
#                             target of drivers/ links one, directly or through another
#   base LINKS                metrology, the analysis, the engine, the control protocol and the
#                             token store link drivers/base, not the device ABI, spdlog or libdl
#   plugin LINKS PLUGIN_SO    the in-process sim plugin links neither the protocol servers nor
#                             libmodbus, and the built .so has no DT_NEEDED on libmodbus
# Exit 0: holds; 1: broken, with every offender listed; 77: cannot check here (skipped).
set -euo pipefail
fail() { echo "FAIL: $*" >&2; exit 1; }
# refuse MESSAGE COMMAND...: COMMAND is a search (grep's exit codes); fails with MESSAGE and
# what it found if it found anything, and fails too if it could not search.
refuse() {
    local message="$1" hits rc=0
    shift
    hits="$("$@")" || rc=$?
    case "$rc" in
    0) fail "$message:"$'\n'"$hits" ;;
    1) ;;
    *) fail "could not search ($*): exit $rc" ;;
    esac
}

# The sim targets: every library of sim/ is gyrocal_sim_* (gyrocal::sim_* as an alias), and
# the in-process plugin is gyrocal_plugin_sim.
sim_target='gyrocal(::|_)sim_[a-z_]+|gyrocal_plugin_sim'

case "${1:-}" in
targets)
    drivers="$2/drivers"
    links="$3"
    [ -f "$links" ] || fail "no link list $links"
    refuse "a CMakeLists.txt under drivers/ names a sim target" \
        find "$drivers" -name CMakeLists.txt -exec grep -nEH "$sim_target" {} +
    n="$(grep -c '^drivers ' "$links" || true)"
    [ "$n" -gt 0 ] || fail "$links lists no target of drivers/"
    refuse "a target of drivers/ links a sim target" grep -E "^drivers .* ($sim_target)( |$)" "$links"
    echo "$n targets of drivers/ link no sim target"
    ;;
base)
    links="$2"
    [ -f "$links" ] || fail "no link list $links"
    n="$(grep -c '^base ' "$links" || true)"
    [ "$n" -gt 0 ] || fail "$links lists no library of the base alone"
    refuse "a library meant to link the base alone does not link gyrocal_base (the list looks wrong)" \
        grep -vE '^base [a-z_]+ (.* )?gyrocal_base( |$)' <(grep '^base ' "$links")
    refuse "a library meant to link the base alone links the device ABI, spdlog or libdl" \
        grep -E "^base .* (gyrocal_api|spdlog::spdlog[a-z_]*|dl)( |$)" "$links"
    echo "$n libraries link the base and not the device ABI"
    ;;
plugin)
    links="$2"
    so="$3"
    [ -f "$links" ] || fail "no link list $links"
    [ -f "$so" ] || fail "no plugin $so (build it first)"
    line="$(grep '^plugin gyrocal_plugin_sim ' "$links")" || fail "$links lists no sim plugin"
    # The physics and the config parser are what it needs; the servers are what it must not.
    grep -qE ' gyrocal_sim_physics( |$)' <<<"$line" || fail "the list looks wrong: $line"
    refuse "the sim plugin links the protocol servers or libmodbus" \
        grep -oE " (gyrocal_sim_servers|PkgConfig::MODBUS|[^ ]*libmodbus[^ ]*)( |$)" <<<"$line"
    if command -v readelf >/dev/null 2>&1; then
        dynamic="$(readelf -d "$so")"
    elif command -v objdump >/dev/null 2>&1; then
        dynamic="$(objdump -p "$so")"
    else
        echo "SKIP: neither readelf nor objdump to read $so's DT_NEEDED" >&2
        exit 77
    fi
    needed="$(grep -E 'NEEDED' <<<"$dynamic" || true)"
    grep -q 'libc\.so' <<<"$needed" || fail "no DT_NEEDED read from $so:"$'\n'"$dynamic"
    refuse "$so needs libmodbus" grep 'libmodbus' <<<"$needed"
    echo "$so links and needs no libmodbus"
    ;;
*)
    echo "usage: $0 targets SOURCE_DIR LINKS | base LINKS | plugin LINKS PLUGIN_SO" >&2
    exit 2
    ;;
esac
