#!/usr/bin/env bash
# An installed gyrocal finds its plugins in the installed plugin directory, not the build
# tree's: install into a temporary prefix and ask `gyrocal drivers` where it looked.
# Usage: install_test.sh BUILD_DIR LIBDIR
set -euo pipefail
build="$1"
libdir="$2"
prefix="$(mktemp -d)"
trap 'rm -rf "$prefix"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >/dev/null || fail "cmake --install"
for plugin in sim modbus serial can trigger; do
    [ -f "$prefix/$libdir/gyrocal/plugins/gyrocal-$plugin.so" ] || fail "gyrocal-$plugin.so not installed"
done
[ -f "$prefix/share/gyrocal/config/sim.yaml" ] || fail "config/sim.yaml not installed"
out="$(env -u GYROCAL_PLUGIN_DIR "$prefix/bin/gyrocal" drivers)" || fail "gyrocal drivers failed"
head -n 1 <<<"$out" | grep -qx "driver plugins in $prefix/$libdir/gyrocal/plugins" \
    || fail "looked in: $(head -n 1 <<<"$out")"
grep -q '^modbus-turntable  (turntable' <<<"$out" || fail "modbus-turntable not listed"
echo "1 passed, 0 failed"
