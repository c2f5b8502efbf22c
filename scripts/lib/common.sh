# Shared by scripts/demo and scripts/test: install what is missing, configure, build.
# Sourced, not run. Works as root, or as a user with sudo.

GYROCAL_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
GYROCAL_BUILD="${GYROCAL_BUILD:-$GYROCAL_ROOT/build}"

# Debian package names, one per need (docs/development.md "Dependencies" says why each is here).
GYROCAL_PACKAGES=(
    cmake ninja-build g++ pkg-config
    libboost-dev libcli11-dev libmodbus-dev libserial-dev libspdlog-dev libyaml-cpp-dev
    nlohmann-json3-dev libsqlite3-dev libssl-dev
    libpqxx-dev postgresql
    libcairo2-dev fonts-dejavu-core fonts-noto-cjk poppler-utils python3
    libxml2-dev libxml2-utils libxmlsec1-dev xmlsec1
    libgtest-dev libgmock-dev
    mbpoll sqlite3 prometheus
    chromium chromium-driver python3-selenium
    scdoc man-db dpkg-dev lintian mmdebstrap
    ccache
)

# ccache, set here rather than in a machine's /etc/ccache.conf (CI has none): paths below the
# checkout are hashed relative to it, so every build folder of one checkout, and other
# checkouts on the same machine, share the objects of a file nobody changed. A variable the
# caller has set wins.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$GYROCAL_ROOT}"

# The time of each phase, for gyrocal_phase_report: "name microseconds" entries, measured with
# bash's EPOCHREALTIME (no bc on a minimal Debian).
GYROCAL_PHASES=()
gyrocal_now_us() { local t="${EPOCHREALTIME/[.,]/}"; echo "$((10#$t))"; }
gyrocal_phase_start() {
    gyrocal_phase_end
    GYROCAL_PHASE_NAME="$1"
    GYROCAL_PHASE_T0="$(gyrocal_now_us)"
}
gyrocal_phase_end() {
    [ -n "${GYROCAL_PHASE_NAME:-}" ] || return 0
    GYROCAL_PHASES+=("$GYROCAL_PHASE_NAME $(($(gyrocal_now_us) - GYROCAL_PHASE_T0))")
    GYROCAL_PHASE_NAME=""
}
gyrocal_seconds() { printf '%d.%d' "$(($1 / 1000000))" "$(($1 % 1000000 / 100000))"; }
# Prints each phase's time and the total on stderr ("    build        312.4 s").
gyrocal_phase_report() {
    gyrocal_phase_end
    local entry total=0
    gyrocal_log "time per phase:"
    for entry in "${GYROCAL_PHASES[@]}"; do
        printf '    %-10s %8s s\n' "${entry% *}" "$(gyrocal_seconds "${entry##* }")" >&2
        total=$((total + ${entry##* }))
    done
    printf '    %-10s %8s s (%d min %02d s)\n' total "$(gyrocal_seconds "$total")" \
        "$((total / 60000000))" "$((total / 1000000 % 60))" >&2
}

gyrocal_log() { printf '==> %s\n' "$*" >&2; }

gyrocal_as_root() {
    if [ "$(id -u)" -eq 0 ]; then
        "$@"
    elif command -v sudo >/dev/null 2>&1; then
        sudo "$@"
    else
        gyrocal_log "need root (or sudo) to run: $*"
        return 1
    fi
}

# Installs the packages that are not installed yet; says nothing when all are there.
gyrocal_ensure_packages() {
    gyrocal_phase_start packages
    local missing=() pkg
    for pkg in "${GYROCAL_PACKAGES[@]}"; do
        if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
            missing+=("$pkg")
        fi
    done
    if [ "${#missing[@]}" -gt 0 ]; then
        gyrocal_log "installing: ${missing[*]}"
        export DEBIAN_FRONTEND=noninteractive
        gyrocal_as_root apt-get update -qq
        gyrocal_as_root apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
    fi
    gyrocal_phase_end
}

# Configures (once) and builds with two jobs; warnings are errors here so they stay at zero.
# GYROCAL_CMAKE_ARGS (an array) adds options to the first configure, e.g. the sanitizers.
# Prefix /usr: the build the tests run is the one the Debian package is made from
# (cmake/Packaging.cmake; the sysconfdir stays the relative `etc`, /etc for that prefix), and a
# temporary prefix still works for `cmake --install --prefix`. Ninja's progress goes to stdout.
gyrocal_build() {
    local generator=() launcher=()
    command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
    command -v ccache >/dev/null 2>&1 &&
        launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
    if [ ! -f "$GYROCAL_BUILD/CMakeCache.txt" ]; then
        gyrocal_phase_start configure
        gyrocal_log "configuring $GYROCAL_BUILD"
        cmake -S "$GYROCAL_ROOT" -B "$GYROCAL_BUILD" "${generator[@]}" "${launcher[@]}" \
            -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGYROCAL_WERROR=ON -DCMAKE_INSTALL_PREFIX=/usr \
            "${GYROCAL_CMAKE_ARGS[@]}" >/dev/null
        gyrocal_phase_end
    elif ! grep -qx 'CMAKE_INSTALL_PREFIX:PATH=/usr' "$GYROCAL_BUILD/CMakeCache.txt"; then
        # A folder configured before the package was made from it (prefix /usr/local).
        gyrocal_phase_start configure
        gyrocal_log "reconfiguring $GYROCAL_BUILD for prefix /usr"
        cmake -DCMAKE_INSTALL_PREFIX=/usr "$GYROCAL_BUILD" >/dev/null
        gyrocal_phase_end
    fi
    gyrocal_phase_start build
    gyrocal_log "building $GYROCAL_BUILD (${GYROCAL_JOBS:-2} jobs)"
    cmake --build "$GYROCAL_BUILD" -j"${GYROCAL_JOBS:-2}"
    gyrocal_phase_end
}
