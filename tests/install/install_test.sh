#!/usr/bin/env bash
# The Debian package installs, works and purges in a clean Debian 12 root: a minimal bookworm
# made by mmdebstrap from Debian's packages (cached as a tarball, so a re-run only unpacks it),
# the .deb installed there with apt (which fetches its dependencies from the mirror), then:
# gyrocald --check on the installed configuration, gyrocal --version, gyrocal drivers, a short
# gyrocal run on the installed simulated station, and apt purge, which removes
# /etc/gyrocal/gyrocald.yaml but leaves the journal's folder /var/lib/gyrocald.
#
# Usage: install_test.sh DEB VERSION
#   DEB      the package (scripts/package makes it)
#   VERSION  the project's version, which gyrocal --version must print
# Exit 77 (skipped) only when the Debian mirror cannot be reached, so no root can be made;
# every other problem fails. Needs root (chroot, mount).
# GYROCAL_TEST_CACHE (default /var/cache/gyrocal-test) keeps the tarball and apt's downloads;
# GYROCAL_TEST_MIRROR overrides the mirror read from /etc/apt.
set -euo pipefail
deb="$(realpath "$1")"
version="$2"
cache="${GYROCAL_TEST_CACHE:-/var/cache/gyrocal-test}"
tarball="$cache/bookworm.tar"
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*" >&2; exit 77; }
step() { printf '%5ss  %s\n' "$SECONDS" "$*"; }

[ -f "$deb" ] || fail "no package at $1 (scripts/package makes it)"
if [ "$(id -u)" -ne 0 ]; then
    # scripts/test runs as root or as a user with sudo.
    if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
        exec sudo -n env GYROCAL_TEST_CACHE="$cache" \
            ${GYROCAL_TEST_MIRROR:+GYROCAL_TEST_MIRROR="$GYROCAL_TEST_MIRROR"} \
            "$0" "$deb" "$version"
    fi
    fail "needs root (or sudo without a password): it makes a chroot"
fi
command -v mmdebstrap >/dev/null || fail "mmdebstrap is not installed (apt-get install mmdebstrap)"

# The mirror this machine's apt uses for bookworm (deb822 .sources or one-line .list).
mirror="$(
    cat /etc/apt/sources.list.d/*.sources 2>/dev/null |
        awk '/^URIs:/ {u = $2} /^Suites:/ && / bookworm( |$)/ {print u; exit}'
)"
if [ -z "$mirror" ]; then
    mirror="$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null |
        awk '$1 == "deb" && $3 == "bookworm" {print $2; exit}')"
fi
mirror="${GYROCAL_TEST_MIRROR:-${mirror:-http://deb.debian.org/debian}}"
step "mirror $mirror"
# A mirror that cannot be reached is the one reason to skip: neither mmdebstrap nor apt can
# work then. Anything else is a failure.
# An HTTP error is an answer: the mirror is there and something else is wrong, so it fails.
reach=0
/usr/bin/python3 - "$mirror/dists/bookworm/Release" <<'PY' || reach=$?
import sys, urllib.error, urllib.request
try:
    urllib.request.urlopen(sys.argv[1], timeout=15).read(64)
except urllib.error.HTTPError as e:
    print(f"{sys.argv[1]}: {e}", file=sys.stderr)
    sys.exit(2)
except (urllib.error.URLError, OSError) as e:
    print(f"{sys.argv[1]}: {getattr(e, 'reason', e)}", file=sys.stderr)
    sys.exit(1)
PY
case "$reach" in
    0) ;;
    1) skip "the Debian mirror $mirror cannot be reached: no clean root can be made" ;;
    *) fail "the Debian mirror $mirror answers, but not with bookworm's Release file" ;;
esac

mkdir -p "$cache/archives/partial"
if [ ! -s "$tarball" ]; then
    step "making $tarball with mmdebstrap (once; later runs unpack it)"
    # The name must end in .tar: mmdebstrap picks its output format by the extension.
    mmdebstrap --quiet --variant=apt bookworm "$cache/bookworm.tmp.tar" "$mirror" ||
        fail "mmdebstrap could not make a bookworm root"
    mv "$cache/bookworm.tmp.tar" "$tarball"
fi

root="$(mktemp -d /var/tmp/gyrocal-install-test.XXXXXX)"
cleanup() {
    for m in var/cache/apt/archives dev proc; do
        mountpoint -q "$root/$m" && umount -l "$root/$m"
    done
    rm -rf --one-file-system "$root"
}
trap cleanup EXIT
step "unpacking the root into $root"
tar -C "$root" -xf "$tarball"
mount -t proc proc "$root/proc"
mount --bind /dev "$root/dev"
mount --bind "$cache/archives" "$root/var/cache/apt/archives"
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
cp "$deb" "$root/tmp/"
in_root() { chroot "$root" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LC_ALL=C.UTF-8 \
                DEBIAN_FRONTEND=noninteractive "$@"; }

step "apt-get install ./$(basename "$deb")"
in_root apt-get update -qq || fail "apt-get update in the root"
in_root apt-get install -y -qq "/tmp/$(basename "$deb")" >"$root/tmp/install.log" 2>&1 ||
    { cat "$root/tmp/install.log" >&2; fail "apt-get install of the package"; }
# Shown, not failed on: apt's and the maintainer scripts' warnings, for the log.
grep -i 'warning\|error' "$root/tmp/install.log" |
    grep -v '^W: Download is performed unsandboxed' >&2 || true

step "what the postinst made"
in_root getent passwd gyrocal >/dev/null || fail "no user gyrocal"
in_root id -nG gyrocal | grep -qw dialout || fail "gyrocal is not in dialout"
for dir in /var/lib/gyrocald /var/log/gyrocald; do
    got="$(in_root stat -c '%a %U:%G' "$dir")" || fail "$dir not made"
    [ "$got" = "750 gyrocal:gyrocal" ] || fail "$dir is $got, not 750 gyrocal:gyrocal"
done
for f in /usr/lib/systemd/system/gyrocald.service /usr/share/doc/gyrocal/copyright \
         /usr/share/doc/gyrocal/changelog.Debian.gz /usr/share/man/man1/gyrocal.1.gz \
         /usr/share/man/man8/gyrocald.8.gz /usr/share/man/man5/gyrocald.yaml.5.gz; do
    [ -f "$root$f" ] || fail "$f not installed"
done

step "gyrocald --check"
in_root gyrocald --config /etc/gyrocal/gyrocald.yaml --check || fail "gyrocald --check: exit $?"

step "gyrocal --version"
got="$(in_root gyrocal --version)" || fail "gyrocal --version: exit $?"
[ "$got" = "gyrocal $version" ] || fail "gyrocal --version says '$got', not 'gyrocal $version'"

step "gyrocal drivers"
out="$(in_root gyrocal drivers)" || fail "gyrocal drivers: exit $?"
plugins=/usr/lib/x86_64-linux-gnu/gyrocal/plugins
head -n 1 <<<"$out" | grep -qx "driver plugins in $plugins" ||
    fail "gyrocal drivers looked in: $(head -n 1 <<<"$out")"
for type in sim-turntable modbus-turntable serial-turntable socketcan-gyro serial-gyro \
            host-trigger modbus-env; do
    grep -q "^$type  (" <<<"$out" || fail "gyrocal drivers does not list $type"
done

step "gyrocal run: 7.1/7.2 on the installed simulated station"
in_root gyrocal run --station /etc/gyrocal/stations/sim.yaml \
    --procedure /usr/share/gyrocal/procedures/k-scale-factor.yaml --out /tmp/run --yes \
    >"$root/tmp/run.out" 2>"$root/tmp/run.err" ||
    { cat "$root/tmp/run.err" >&2; fail "gyrocal run: exit $?"; }
for f in raw.csv results.json certificate.pdf certificate.xml; do
    [ -s "$root/tmp/run/$f" ] || fail "gyrocal run wrote no $f"
done
head -c 5 "$root/tmp/run/certificate.pdf" | grep -q '^%PDF-' || fail "certificate.pdf is no PDF"
# The Chinese labels in the package's dependency fonts-noto-cjk, embedded: the font's name is in
# the PDF's (uncompressed) font dictionaries.
grep -aq 'NotoSansCJK' "$root/tmp/run/certificate.pdf" ||
    fail "certificate.pdf embeds no Noto Sans CJK: the Chinese labels have no font"
# The DCC against the schemas the package installed, offline.
XML_CATALOG_FILES="$root/usr/share/gyrocal/dcc/catalog.xml" \
    xmllint --nonet --noout --schema "$root/usr/share/gyrocal/dcc/dcc.xsd" \
    "$root/tmp/run/certificate.xml" 2>"$root/tmp/xmllint.err" ||
    { cat "$root/tmp/xmllint.err" >&2; fail "certificate.xml does not validate"; }
grep -q 'scale factor K .* counts/°' "$root/tmp/run.out" ||
    fail "gyrocal run printed no scale factor K: $(cat "$root/tmp/run.out")"

step "apt-get purge gyrocal keeps the journal's folder"
echo "a laboratory's record" >"$root/var/lib/gyrocald/keep.txt"
in_root apt-get purge -y -qq gyrocal >"$root/tmp/purge.log" 2>&1 ||
    { cat "$root/tmp/purge.log" >&2; fail "apt-get purge gyrocal"; }
[ -f "$root/var/lib/gyrocald/keep.txt" ] || fail "purge removed /var/lib/gyrocald/keep.txt"
[ ! -e "$root/etc/gyrocal/gyrocald.yaml" ] || fail "purge left /etc/gyrocal/gyrocald.yaml"
[ ! -e "$root/etc/gyrocal" ] || fail "purge left /etc/gyrocal: $(find "$root/etc/gyrocal")"
[ ! -e "$root/usr/bin/gyrocal" ] || fail "purge left /usr/bin/gyrocal"

step "passed"
echo "1 passed, 0 failed"
