#!/usr/bin/env bash
# gyrocald and gyrocal-archive as systemd gets them: the build installed into a temporary prefix
# (the `install` step, a CTest fixture shared by the checks below), then one check per
# invocation:
#   install   cmake --install BUILD --prefix PREFIX (into an emptied PREFIX)
#   layout    every file of the install layout is there (bin/gyrocal and sbin/gyrocald
#             included), and the installed station and procedures load together
#   paths     the installed unit and gyrocald.yaml name the prefix they were installed to
#   verify    `systemd-analyze verify` passes on the installed unit, without a warning about it
#   exposure  `systemd-analyze security --offline=yes` rates the unit at most 1.4 (issue 14)
#   archive-verify, archive-exposure
#             the same two for gyrocal-archive.service (issue 26), with the same bound
#   accounts  sysusers.d and tmpfiles.d, applied to an empty root, make the users (gyrocal,
#             gyrocal-archive), their groups and the directories with the units' owners and
#             modes (needs root: skipped as 77)
#   clean     removes PREFIX
# Usage: systemd_test.sh CHECK BUILD_DIR PREFIX BINDIR SBINDIR LIBDIR SYSCONFDIR DATADIR
#                        UNITDIR SYSUSERSDIR TMPFILESDIR
# (the directories as CMake has them: GNUInstallDirs' and GYROCAL_SYSTEMD_UNITDIR etc.)
set -euo pipefail
check="$1" build="$2" prefix="$3" bindir="$4" sbindir="$5" libdir="$6" sysconfdir="$7"
datadir="$8" unitdir="$9" sysusersdir="${10}" tmpfilesdir="${11}"
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*"; exit 77; }

for d in "$bindir" "$sbindir" "$libdir" "$sysconfdir" "$datadir" "$unitdir" "$sysusersdir" \
         "$tmpfilesdir"; do
    # An absolute directory would be installed outside the temporary prefix: into this host.
    [[ "$d" != /* ]] || skip "install directory $d is absolute; this test installs into a prefix"
done
unit="$prefix/$unitdir/gyrocald.service"
case "$check" in
archive-*)
    unit="$prefix/$unitdir/gyrocal-archive.service"
    check="${check#archive-}"
    ;;
esac
name="$(basename "$unit" .service)"
config="$prefix/$sysconfdir/gyrocal/gyrocald.yaml"

case "$check" in
install)
    rm -rf "$prefix"
    mkdir -p "$prefix"
    cmake --install "$build" --prefix "$prefix" >/dev/null || fail "cmake --install"
    echo "installed into $prefix"
    ;;

layout)
    missing=0
    expect() { # expect -f|-x PATH: a regular file, or an executable one
        if ! test "$1" "$prefix/$2"; then
            echo "missing: $2" >&2
            missing=$((missing + 1))
        fi
    }
    expect -f "$unitdir/gyrocald.service"
    expect -f "$unitdir/gyrocal-archive.service"
    expect -f "$sysusersdir/gyrocal.conf"
    expect -f "$tmpfilesdir/gyrocal.conf"
    expect -f "$sysconfdir/gyrocal/gyrocald.yaml"
    expect -f "$sysconfdir/gyrocal/stations/sim.yaml"
    for p in turntable-modbus env-modbus gyro-can; do
        expect -f "$sysconfdir/gyrocal/stations/protocols/$p.yaml"
    done
    src="$(cd "$(dirname "$0")/../../.." && pwd)" # every procedure of the source tree
    for p in "$src"/procedures/clause7/*.yaml; do
        expect -f "$datadir/gyrocal/procedures/$(basename "$p")"
    done
    for p in sim modbus serial can trigger; do
        expect -f "$libdir/gyrocal/plugins/gyrocal-$p.so"
    done
    expect -x "$bindir/gyrocal"
    expect -x "$sbindir/gyrocald" # installed by daemon/gyrocald
    expect -x "$sbindir/gyrocal-archive" # installed by archive/
    [ ! -e "$prefix/$datadir/gyrocal/config/gyrocald.yaml.in" ] \
        || fail "the template config/gyrocald.yaml.in was installed"
    [ "$missing" -eq 0 ] || fail "$missing files missing from the install"
    # The installed station file and procedures are the ones gyrocald will be given.
    env -u GYROCAL_PLUGIN_DIR "$prefix/$bindir/gyrocal" validate \
        --station "$prefix/$sysconfdir/gyrocal/stations/sim.yaml" \
        --procedure "$prefix/$datadir/gyrocal/procedures/full.yaml" >/dev/null \
        || fail "gyrocal validate on the installed station and procedure"
    echo "every file in place"
    ;;

paths)
    [ -f "$unit" ] || fail "no unit at $unit"
    want="ExecStart=$prefix/$sbindir/gyrocald --config $prefix/$sysconfdir/gyrocal/gyrocald.yaml"
    grep -qxF "$want" "$unit" || fail "the unit lacks '$want': $(grep '^ExecStart=' "$unit")"
    ! grep -nE '@[A-Z_]+@' "$unit" || fail "an unsubstituted @VARIABLE@ in the unit"
    for line in "plugins: $prefix/$libdir/gyrocal/plugins" \
                "stations: $prefix/$sysconfdir/gyrocal/stations" \
                "procedures: $prefix/$datadir/gyrocal/procedures" \
                "socket: /run/gyrocald/gyrocald.sock" \
                "database: /var/lib/gyrocald/journal.sqlite"; do
        grep -qxF "$line" "$config" || fail "gyrocald.yaml lacks '$line'"
    done
    ! grep -nE '@[A-Z_]+@' "$config" || fail "an unsubstituted @VARIABLE@ in gyrocald.yaml"
    # The daemon accepts its installed config: every key known, every value in range.
    "$prefix/$sbindir/gyrocald" --config "$config" --check \
        || fail "gyrocald --check refuses the installed gyrocald.yaml"
    echo "unit and config name $prefix"
    ;;

verify)
    [ -f "$unit" ] || fail "no unit at $unit"
    # verify exits 0 on an unknown key or a bad value (it only warns), so its output about the
    # unit counts as a failure too. It checks that ExecStart's binary exists: sbin/gyrocald or
    # sbin/gyrocal-archive. It does not look the user up: User= need not exist on this machine.
    # A Documentation=man:PAGE(N) is checked with man(1): the install's own pages are where it
    # looks (gyrocal-archive.service names gyrocal-archive(8)), as they are on a host with the
    # package installed.
    for doc in $(sed -n 's/^Documentation=//p' "$unit"); do
        page="${doc#man:}" && page="${page%%(*}" section="${doc##*(}" && section="${section%)}"
        compgen -G "$prefix/$datadir/man/man$section/$page.$section*" >/dev/null \
            || skip "the unit documents $doc; the install has no manual pages (GYROCAL_MANPAGES)"
    done
    status=0
    out="$(MANPATH="$prefix/$datadir/man" systemd-analyze verify "$unit" 2>&1)" || status=$?
    [ -z "$out" ] || echo "$out"
    [ "$status" -eq 0 ] || fail "systemd-analyze verify exited $status"
    ! grep -q "$name" <<<"$out" || fail "systemd-analyze verify warned about the unit"
    echo "systemd-analyze verify: clean"
    ;;

exposure)
    [ -f "$unit" ] || fail "no unit at $unit"
    out="$(systemd-analyze security --offline=yes "$unit")" || fail "systemd-analyze security"
    score="$(sed -n 's/.*Overall exposure level for [^:]*: \([0-9][0-9.]*\).*/\1/p' <<<"$out")"
    [ -n "$score" ] || fail "no exposure level in: $out"
    echo "$name exposure: $score"
    awk -v s="$score" 'BEGIN { exit !(s <= 1.4) }' || {
        grep '✗' <<<"$out" >&2 || true
        fail "exposure $score is above 1.4"
    }
    # The limits that keep one client, procedure or archive pass from taking the PC down with
    # the service.
    for key in LimitNOFILE MemoryMax TasksMax IPAddressDeny PrivateUsers; do
        grep -q "^$key=" "$unit" || fail "the unit sets no $key="
    done
    ;;

accounts)
    [ "$(id -u)" -eq 0 ] || skip "systemd-tmpfiles needs root to give the directories their owner"
    root="$prefix/accounts-root"
    rm -rf "$root"
    mkdir -p "$root/etc"
    systemd-sysusers --root="$root" "$prefix/$sysusersdir/gyrocal.conf" \
        || fail "systemd-sysusers"
    IFS=: read -r _ _ uid gid _ home shell < <(grep '^gyrocal:' "$root/etc/passwd") \
        || fail "no user gyrocal in $root/etc/passwd"
    [ "$home" = /var/lib/gyrocald ] || fail "home $home"
    [ "$uid" -lt 1000 ] || fail "uid $uid is not a system uid"
    [ "$(awk -F: '$1 == "gyrocal" { print $3 }' "$root/etc/group")" = "$gid" ] \
        || fail "gyrocal's primary group is not the group gyrocal"
    awk -F: '$1 == "dialout" { split($4, m, ","); for (i in m) if (m[i] == "gyrocal") f = 1 }
             END { exit !f }' "$root/etc/group" || fail "gyrocal is not a member of dialout"
    echo "user gyrocal: uid $uid, group gyrocal ($gid), home $home, shell $shell, in dialout"
    # gyrocal-archive.service's User=: a system user of its own, reading the journals as a
    # member of group gyrocal.
    IFS=: read -r _ _ auid _ < <(grep '^gyrocal-archive:' "$root/etc/passwd") \
        || fail "no user gyrocal-archive in $root/etc/passwd"
    [ "$auid" -lt 1000 ] || fail "gyrocal-archive's uid $auid is not a system uid"
    awk -F: '$1 == "gyrocal" { n = split($4, m, ",")
                               for (i = 1; i <= n; i++) if (m[i] == "gyrocal-archive") f = 1 }
             END { exit !f }' "$root/etc/group" || fail "gyrocal-archive is not in group gyrocal"
    echo "user gyrocal-archive: uid $auid, in group gyrocal"
    systemd-tmpfiles --root="$root" --create "$prefix/$tmpfilesdir/gyrocal.conf" \
        || fail "systemd-tmpfiles --create"
    for d in var/lib/gyrocald var/log/gyrocald; do
        got="$(stat -c '%a %u %g' "$root/$d")" || fail "/$d not created"
        [ "$got" = "750 $uid $gid" ] || fail "/$d is '$got', want '750 $uid $gid'"
    done
    echo "/var/lib/gyrocald, /var/log/gyrocald: 0750 gyrocal:gyrocal"
    ;;

clean)
    rm -rf "$prefix"
    ;;

*)
    fail "unknown check $check"
    ;;
esac
