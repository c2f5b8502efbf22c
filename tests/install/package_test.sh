#!/usr/bin/env bash
# Makes the Debian package from BUILD_DIR with cpack (cmake/Packaging.cmake), from the objects
# the build already has: nothing is compiled here. Leaves BUILD_DIR/gyrocal_<version>-1_<arch>.deb
# for install.deb.clean_bookworm_root and install.deb.lintian, and checks that its binaries
# carry Debian's hardening (cmake/Hardening.cmake): BIND_NOW, and stack protector and
# fortified calls in gyrocald.
# Usage: package_test.sh BUILD_DIR
set -euo pipefail
build="$1"
fail() { echo "FAIL: $*" >&2; exit 1; }

rm -f "$build"/gyrocal_*.deb
(cd "$build" && cpack -G DEB --config CPackConfig.cmake) || fail "cpack -G DEB"
debs=("$build"/gyrocal_*.deb)
[ "${#debs[@]}" -eq 1 ] && [ -f "${debs[0]}" ] || fail "expected one gyrocal_*.deb in $build"
deb="${debs[0]}"
echo "made $deb"

unpacked="$(mktemp -d)"
trap 'rm -rf "$unpacked"' EXIT
dpkg-deb -x "$deb" "$unpacked"
daemon="$unpacked/usr/sbin/gyrocald"
[ -x "$daemon" ] || fail "no usr/sbin/gyrocald in the package"
readelf -dW "$daemon" | grep -q 'BIND_NOW' || fail "gyrocald is not linked with -z now"
readelf -lW "$daemon" | grep -q 'GNU_RELRO' || fail "gyrocald is not linked with -z relro"
symbols="$(readelf --dyn-syms -W "$daemon")"
grep -q '__stack_chk_fail' <<<"$symbols" || fail "gyrocald has no stack protector"
grep -qE '__[a-z]+_chk@' <<<"$symbols" || fail "gyrocald calls no fortified function"
echo "gyrocald: BIND_NOW, RELRO, stack protector, fortified calls"
